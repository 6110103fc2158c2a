//! The initial estimate: a plane homography from world points to sensor
//! coordinates (distortion ignored), decomposed with a known focal length
//! or camera height. Well posed for a camera looking straight down, where
//! Tsai's classic linear stage is not.

use nalgebra::{DMatrix, Matrix3, Vector3};

use crate::points::PointPair;
use crate::tsai::{SensorConstants, TsaiCamera, TsaiParameters};

/// Normalising similarity (Hartley): centroid to 0, mean distance sqrt(2).
fn normaliser(points: impl Iterator<Item = (f64, f64)> + Clone) -> Matrix3<f64> {
    let n = points.clone().count().max(1) as f64;
    let (mx, my) = points
        .clone()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let d = points.map(|(x, y)| (x - mx).hypot(y - my)).sum::<f64>() / n;
    let s = if d > 0.0 { 2f64.sqrt() / d } else { 1.0 };
    Matrix3::new(s, 0.0, -s * mx, 0.0, s, -s * my, 0.0, 0.0, 1.0)
}

/// DLT homography H with sensor ~ H world (both as (x, y, 1)).
pub fn homography(world: &[(f64, f64)], sensor: &[(f64, f64)]) -> Option<Matrix3<f64>> {
    let tw = normaliser(world.iter().copied());
    let ts = normaliser(sensor.iter().copied());
    let mut a = DMatrix::<f64>::zeros(2 * world.len(), 9);
    for (k, (w, s)) in world.iter().zip(sensor).enumerate() {
        let w = tw * Vector3::new(w.0, w.1, 1.0);
        let s = ts * Vector3::new(s.0, s.1, 1.0);
        let (x, y) = (w.x / w.z, w.y / w.z);
        let (u, v) = (s.x / s.z, s.y / s.z);
        let r = 2 * k;
        a.row_mut(r)
            .copy_from_slice(&[-x, -y, -1.0, 0.0, 0.0, 0.0, u * x, u * y, u]);
        a.row_mut(r + 1)
            .copy_from_slice(&[0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v]);
    }
    // The null vector of A: the eigenvector of A^T A of the smallest eigenvalue.
    let ata = a.transpose() * &a;
    let eig = ata.symmetric_eigen();
    let (i, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    let h = eig.eigenvectors.column(i);
    let hn = Matrix3::from_row_slice(h.as_slice());
    let h = ts.try_inverse()? * hn * tw;
    h.iter().all(|v| v.is_finite()).then_some(h)
}

/// What the user knows of the scale.
#[derive(Debug, Clone, Copy)]
pub struct ScaleHint {
    pub focal_mm: Option<f64>,
    pub height_m: Option<f64>,
}

/// Initial parameters from the homography; principal point at the image
/// centre, sx = 1, no distortion.
pub fn initial_parameters(
    points: &[PointPair],
    sensor: SensorConstants,
    plane_z_m: f64,
    hint: ScaleHint,
) -> Option<TsaiParameters> {
    let mut params = TsaiParameters {
        rx: 0.0,
        ry: 0.0,
        rz: 0.0,
        tx: 0.0,
        ty: 0.0,
        tz: 1.0,
        f: hint.focal_mm.unwrap_or(1.0),
        kappa1: 0.0,
        cx: sensor.width_px as f64 / 2.0,
        cy: sensor.height_px as f64 / 2.0,
        sx: 1.0,
        kappa2: 0.0,
    };
    let camera = TsaiCamera { sensor, params };
    let world: Vec<(f64, f64)> = points.iter().map(|p| p.world).collect();
    let sens: Vec<(f64, f64)> = points
        .iter()
        .map(|p| camera.image_to_sensor(p.image.0, p.image.1))
        .collect();
    let h = homography(&world, &sens)?;
    // Near fronto-parallel, h = lambda K [r1 r2 t] gives f = tz |h1_xy| / h33
    // (exact when r31 = 0): the height fixes the focal length.
    let f = match (hint.focal_mm, hint.height_m) {
        (Some(f), _) => f,
        (None, Some(height)) => {
            // The homography sees the marker plane, this far below the camera.
            let tz = height - plane_z_m;
            tz * (h[(0, 0)].hypot(h[(1, 0)]) + h[(0, 1)].hypot(h[(1, 1)])) / 2.0 / h[(2, 2)].abs()
        }
        (None, None) => return None,
    };
    let m = Matrix3::new(1.0 / f, 0.0, 0.0, 0.0, 1.0 / f, 0.0, 0.0, 0.0, 1.0) * h;
    let (m1, m2, m3) = (m.column(0), m.column(1), m.column(2));
    let mut lambda = (m1.norm() + m2.norm()) / 2.0;
    if m3.z / lambda < 0.0 {
        lambda = -lambda;
    }
    let r1 = m1 / lambda;
    let r2 = m2 / lambda;
    let r3 = r1.cross(&r2);
    let approx = Matrix3::from_columns(&[r1, r2, r3]);
    let svd = approx.svd(true, true);
    let mut r = svd.u? * svd.v_t?;
    if r.determinant() < 0.0 {
        r = -r;
    }
    let t = m3 / lambda;
    // The homography maps the plane z = plane_z; shift to z = 0's frame:
    // p_c = R (x, y, h) + T_h  =>  T = T_h - R (0, 0, h) ... as T_h = T + R e3 h.
    let t = t - r.column(2) * plane_z_m;
    let (rx, ry, rz) = TsaiParameters::angles_of(&r);
    params.rx = rx;
    params.ry = ry;
    params.rz = rz;
    params.tx = t.x;
    params.ty = t.y;
    params.tz = t.z;
    params.f = f;
    params
        .to_array()
        .iter()
        .all(|v| v.is_finite())
        .then_some(params)
}
