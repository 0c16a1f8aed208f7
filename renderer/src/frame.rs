//! What one rendered view produces.

/// The images of one rendered view, row-major, row 0 at the top.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderedFrame {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// RGB 8 bit, 3 bytes per pixel; empty when colour was not requested.
    pub rgb: Vec<u8>,
    /// z-depth (distance along the optical axis) in metres; 0 where nothing was hit.
    pub depth_meters: Vec<f32>,
    /// Instance id per pixel; 0 where nothing was hit.
    pub instance_ids: Vec<u32>,
}

impl RenderedFrame {
    /// The box of every instance id in [`Self::instance_ids`], 0 included, in ascending id order
    /// ([`crate::boxes::instance_boxes`]).
    #[must_use]
    pub fn instance_boxes(&self) -> Vec<schema::sequence::InstanceBox> {
        crate::boxes::instance_boxes(&self.instance_ids, self.width)
    }
}
