//! FROSS: online 3D semantic scene graphs, and their evaluation.
