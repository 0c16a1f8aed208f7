//! 3RScan + 3DSSG (docs/3rscan.md): generated 3RScan-format scans ([`synth`]), the rendering
//! `rio_renderer_render_all <data> <scan> sequence 0` does ([`render`], [`frame`]), FROSS's
//! ScanNet label set ([`labels`]) and the 2D scene graph export of `boxes2coco.py`'s 3RScan
//! branch ([`export`]).

pub mod demo;
pub mod doctor;
pub mod evaluate;
pub mod export;
pub mod frame;
pub mod fross_inputs;
pub mod labels;
pub mod render;
pub mod synth;
