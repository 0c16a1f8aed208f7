//! The fross crate's integration tests, one binary: the formulas, the graph, the evaluation,
//! Kim et al.'s baseline and predicted 2D scene graphs.

mod eval;
mod formulas;
mod graph;
mod kim;
mod predicted;
