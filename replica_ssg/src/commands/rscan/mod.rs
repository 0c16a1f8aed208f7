//! 3RScan + 3DSSG (docs/3rscan.md): generated 3RScan-format scans ([`synth`]), the rendering
//! `rio_renderer_render_all <data> <scan> sequence 0` does ([`render`], [`frame`]), FROSS's
//! ScanNet label set ([`labels`]) and the 2D scene graph export of `boxes2coco.py`'s 3RScan
//! branch ([`export`]).

/// Which dataset and label set `fross` and `eval` work on (FROSS's `--label_categories`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum LabelCategories {
    /// ReplicaSSG: `2DSG/`, `ReplicaSSG/`, Visual Genome classes and predicates.
    #[default]
    #[value(name = "replica")]
    Replica,
    /// 3RScan + 3DSSG: `2DSG20/`, `3DSSG_subset/`, the 20 ScanNet classes and 7 predicates,
    /// rendered depth, images turned a quarter (docs/3rscan.md section 7).
    #[value(name = "scannet")]
    Scannet,
}

pub mod demo;
pub mod doctor;
pub mod evaluate;
pub mod export;
pub mod frame;
pub mod fross_inputs;
pub mod labels;
pub mod render;
pub mod synth;
