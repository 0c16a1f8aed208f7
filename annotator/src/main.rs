//! Annotator app.
fn main() {}
