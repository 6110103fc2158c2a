//! The lab's six overhead cameras as built (thesis 2.1.8): where they hang
//! and what they are, before any calibration.

/// A row of identical overhead cameras along the tunnel, each looking
/// straight down with its long image side across the tunnel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraLayout {
    /// Cameras in the row, named `cam1` (upwind) to `camN`.
    pub cameras: usize,
    /// The first camera's lens above x = `first_x_m` (along the tunnel).
    pub first_x_m: f64,
    /// Distance between neighbouring cameras along the tunnel, metres.
    pub spacing_m: f64,
    /// Every lens above y = `y_m` (across the tunnel), metres.
    pub y_m: f64,
    /// Lens height above the floor, metres: the thesis's lens-to-marker
    /// distance (about 1.6 m) plus `marker_height_m`.
    pub height_m: f64,
    /// The robots' LEDs above the floor, metres: the plane the cameras'
    /// image-to-world maps onto.
    pub marker_height_m: f64,
    /// Image width and height, pixels.
    pub image_size_px: (u32, u32),
    /// Square pixels of this size, millimetres.
    pub pixel_size_mm: f64,
    /// The lenses' nominal focal length, millimetres.
    pub focal_mm: f64,
}

/// The lab's six cameras over the 18 m x 4 m floor (`datasets::Arena::LAB`):
/// one every 3 m from x = 1.5 m, on the centre line, 1024x768 sensors of
/// 4.6 um pixels behind 1.8 mm lenses. The thesis's 1.6 m (2.1.8) is from
/// the lens to the marker on the robot under a ceiling about 1.9 m high:
/// the lenses hang 1.7 m above the floor, the LEDs 10 cm up. At the marker
/// plane one camera sees about 5.0 m across and 3.5 m along the tunnel (with
/// the lenses' distortion, `synth::lab_cameras`), so neighbours overlap by
/// about 45 cm.
pub const LAB_CAMERAS: CameraLayout = CameraLayout {
    cameras: 6,
    first_x_m: 1.5,
    spacing_m: 3.0,
    y_m: 2.0,
    height_m: 1.7,
    marker_height_m: 0.1,
    image_size_px: (1024, 768),
    pixel_size_mm: 0.0046,
    focal_mm: 1.8,
};

impl CameraLayout {
    /// Camera `k`'s name (0-based `k`): `cam1`, `cam2`, ...
    pub fn name(&self, k: usize) -> String {
        format!("cam{}", k + 1)
    }

    /// The floor point (x, y) under camera `k`'s lens (0-based `k`), metres.
    pub fn centre(&self, k: usize) -> (f64, f64) {
        (self.first_x_m + self.spacing_m * k as f64, self.y_m)
    }
}
