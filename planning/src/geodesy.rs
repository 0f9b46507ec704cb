//! The local frame of charts, scenarios and AIS positions: the exact east/north/up tangent plane of the WGS84 ellipsoid
//! at a datum (geodetic → earth-centred earth-fixed → ENU rotation), of which the planner uses east
//! and north. A flat-earth scaling by the radii of curvature at the datum is within 1 cm only to
//! about 2 km; on a 15 km route it is metres off, and this is exact at any range (points are taken at
//! the ellipsoid's surface, height 0).

use nalgebra::{Matrix3, Vector2, Vector3};

/// WGS84 semi-major axis, metres.
const A: f64 = 6_378_137.0;
/// WGS84 first eccentricity squared, `f (2 − f)` with `f = 1/298.257223563`.
const E2: f64 = 6.694_379_990_141_33e-3;

/// Earth-centred earth-fixed coordinates of a point at height 0, metres.
fn ecef(lat_deg: f64, lon_deg: f64) -> Vector3<f64> {
    let (phi, lam) = (lat_deg.to_radians(), lon_deg.to_radians());
    let n = A / (1.0 - E2 * phi.sin().powi(2)).sqrt();
    Vector3::new(n * phi.cos() * lam.cos(), n * phi.cos() * lam.sin(), n * (1.0 - E2) * phi.sin())
}

/// A local east/north frame about a datum (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    lat0_deg: f64,
    lon0_deg: f64,
    origin: Vector3<f64>,
    /// Rows: the east, north and up unit vectors at the datum, in ECEF.
    to_enu: Matrix3<f64>,
}

impl LocalFrame {
    /// The frame about `(lat0, lon0)` degrees.
    ///
    /// ```
    /// let f = planning::geodesy::LocalFrame::new(50.0, -4.0);
    /// let p = f.to_local(50.001, -4.0);
    /// assert!((p.y - 111.2).abs() < 0.1 && p.x.abs() < 1e-6); // 0.001° of latitude ≈ 111 m
    /// ```
    pub fn new(lat0_deg: f64, lon0_deg: f64) -> LocalFrame {
        let (phi, lam) = (lat0_deg.to_radians(), lon0_deg.to_radians());
        let (sp, cp, sl, cl) = (phi.sin(), phi.cos(), lam.sin(), lam.cos());
        let to_enu = Matrix3::new(-sl, cl, 0.0, -sp * cl, -sp * sl, cp, cp * cl, cp * sl, sp);
        LocalFrame { lat0_deg, lon0_deg, origin: ecef(lat0_deg, lon0_deg), to_enu }
    }

    /// East/north metres of a latitude/longitude in degrees (at height 0).
    pub fn to_local(&self, lat_deg: f64, lon_deg: f64) -> Vector2<f64> {
        let enu = self.to_enu * (ecef(lat_deg, lon_deg) - self.origin);
        Vector2::new(enu.x, enu.y)
    }

    /// The datum, latitude and longitude in degrees.
    pub fn datum_deg(&self) -> (f64, f64) {
        (self.lat0_deg, self.lon0_deg)
    }

    /// Latitude and longitude in degrees of east/north metres, the inverse of
    /// [`to_local`](LocalFrame::to_local): Newton's method on the two coordinates from the
    /// flat-earth guess, to 1e-9 m.
    ///
    /// ```
    /// let f = planning::geodesy::LocalFrame::new(-33.86, 151.2);
    /// let (lat, lon) = f.to_geodetic(nalgebra::Vector2::new(12_000.0, -7_500.0));
    /// assert!((f.to_local(lat, lon) - nalgebra::Vector2::new(12_000.0, -7_500.0)).norm() < 1e-6);
    /// ```
    pub fn to_geodetic(&self, p: Vector2<f64>) -> (f64, f64) {
        let phi = self.lat0_deg.to_radians();
        let w = (1.0 - E2 * phi.sin().powi(2)).sqrt();
        let m_per_deg = (A * (1.0 - E2) / (w * w * w)).to_radians();
        let e_per_deg = (A / w * phi.cos()).to_radians().max(1e-6);
        let (mut lat, mut lon) = (self.lat0_deg + p.y / m_per_deg, self.lon0_deg + p.x / e_per_deg);
        for _ in 0..20 {
            let r = p - self.to_local(lat, lon);
            if r.norm() < 1e-9 {
                break;
            }
            // the Jacobian of to_local, by differences of 1e-7°
            let h = 1e-7;
            let q = self.to_local(lat, lon);
            let dlat = (self.to_local(lat + h, lon) - q) / h;
            let dlon = (self.to_local(lat, lon + h) - q) / h;
            let j = nalgebra::Matrix2::new(dlon.x, dlat.x, dlon.y, dlat.y);
            let Some(step) = j.try_inverse().map(|ji| ji * r) else { break };
            (lon, lat) = (lon + step.x, lat + step.y);
        }
        (lat, (lon + 540.0).rem_euclid(360.0) - 180.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tangent_plane_is_exact_at_long_range() {
        let f = LocalFrame::new(50.0, -4.0);
        // 15 km east and north: the plane's distance equals the ECEF chord's horizontal part
        let (lat, lon) = f.to_geodetic(Vector2::new(15_000.0, 15_000.0));
        let enu = f.to_enu * (ecef(lat, lon) - f.origin);
        assert!((enu.x - 15_000.0).abs() < 1e-6 && (enu.y - 15_000.0).abs() < 1e-6);
        // the earth falls away below the plane: 35 m at 21 km
        assert!(enu.z < -30.0 && enu.z > -40.0, "{}", enu.z);
        // round trips near the poles and across the antimeridian
        for (lat0, lon0) in [(89.0, 0.0), (-60.0, 179.99), (0.0, -179.999)] {
            let f = LocalFrame::new(lat0, lon0);
            for p in [Vector2::new(5_000.0, -3_000.0), Vector2::new(-20_000.0, 10_000.0)] {
                let (lat, lon) = f.to_geodetic(p);
                assert!((f.to_local(lat, lon) - p).norm() < 1e-6, "{lat0},{lon0}: {p}");
            }
        }
    }
}
