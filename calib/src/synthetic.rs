//! Point pairs generated from known parameters: the golden data of the
//! tests and the benchmark.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::points::PointPair;
use crate::tsai::{SensorConstants, TsaiCamera, TsaiParameters};

/// A camera hung by hand, looking down with a few degrees of tilt (about 3
/// across, 2 along, 1 of yaw) over the floor near (2, 1.3) m, with `sensor`,
/// a lens of focal length `focal_mm`, Tz = `tz_m` (for a camera this close
/// to straight down, about its height above the floor), strong barrel
/// distortion (kappa1 = 0.03 /mm^2: 1 + kappa r^2 = 1.26 at the corners of
/// a 1024x768 sensor of 4.6 um pixels) and its principal point a few pixels
/// off the image centre; one radial term (kappa2 = 0). The lab's sensor,
/// lens and height are the `lab` crate's (`synth::tilted_lab_camera` is
/// this camera with them and the lab lens's second radial term).
pub fn tilted_camera(sensor: SensorConstants, focal_mm: f64, tz_m: f64) -> TsaiCamera {
    TsaiCamera {
        sensor,
        params: TsaiParameters {
            rx: std::f64::consts::PI - 0.05,
            ry: 0.035,
            rz: 0.02,
            tx: -2.1,
            ty: 1.3,
            tz: tz_m,
            f: focal_mm,
            kappa1: 0.03,
            cx: sensor.width_px as f64 / 2.0 + 3.0,
            cy: sensor.height_px as f64 / 2.0 - 4.0,
            sx: 1.0,
            kappa2: 0.0,
        },
    }
}

/// `n` pairs at uniformly random image points of `camera` (kept where they
/// map), world points on the plane z = `plane_z_m`, and image coordinates
/// with Gaussian noise of `noise_px` (Box-Muller, seeded).
pub fn point_pairs(
    camera: &TsaiCamera,
    n: usize,
    plane_z_m: f64,
    noise_px: f64,
    seed: u64,
) -> Vec<PointPair> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (w, h) = (
        camera.sensor.width_px as f64,
        camera.sensor.height_px as f64,
    );
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let (u, v) = (rng.random::<f64>() * w, rng.random::<f64>() * h);
        let Some(world) = camera.image_to_world(u, v, plane_z_m) else {
            continue;
        };
        let mut normal = || {
            let (a, b): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
            (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
        };
        let (nu, nv) = (noise_px * normal(), noise_px * normal());
        out.push(PointPair {
            image: (u + nu, v + nv),
            world,
        });
    }
    out
}

/// Moves the world points of the first `count` pairs seen farther than
/// `radius_px` from the image centre of `sensor` by `shift_m.0` to
/// `shift_m.1` metres in random directions (seeded): a badly reconstructed
/// image border, where least squares and minimax differ by centimetres.
/// Returns how many moved (fewer than `count` if fewer lie that far out).
pub fn shift_border_points(
    points: &mut [PointPair],
    sensor: &SensorConstants,
    radius_px: f64,
    count: usize,
    shift_m: (f64, f64),
    seed: u64,
) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let centre = (sensor.width_px as f64 / 2.0, sensor.height_px as f64 / 2.0);
    let mut shifted = 0;
    for p in points.iter_mut() {
        if shifted == count {
            break;
        }
        if (p.image.0 - centre.0).hypot(p.image.1 - centre.1) > radius_px {
            let a = rng.random::<f64>() * std::f64::consts::TAU;
            let d = shift_m.0 + (shift_m.1 - shift_m.0) * rng.random::<f64>();
            p.world = (p.world.0 + d * a.cos(), p.world.1 + d * a.sin());
            shifted += 1;
        }
    }
    shifted
}
