//! The orbit camera: the view the user turns with the mouse, kept as a target, two angles and a
//! distance, and turned into a scene camera for each render.

use glam::DVec3;
use gse_core::scene::{Camera, Projection};

/// An orbit around a target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// The point orbited and looked at.
    pub target: DVec3,
    /// Angle about the up (y) axis, radians.
    pub yaw: f64,
    /// Angle above the horizontal, radians, kept inside (−89°, 89°).
    pub pitch: f64,
    /// Distance from the target.
    pub distance: f64,
    /// Vertical field of view, degrees; for an orthographic view, the angle its height spans
    /// from the eye at the target's distance (so that zooming scales it, and switching the
    /// projection keeps the target's size).
    pub fov: f64,
    /// Parallel rays instead of a pinhole's.
    pub orthographic: bool,
}

impl Orbit {
    /// The orbit that reproduces a scene camera.
    pub fn from_camera(c: &Camera) -> Orbit {
        let d = c.position() - c.look_at();
        let distance = d.length();
        let pitch = (d.y / distance).clamp(-1.0, 1.0).asin();
        let yaw = d.x.atan2(d.z);
        Orbit {
            target: c.look_at(),
            yaw,
            pitch,
            distance,
            fov: c.fov_deg(),
            orthographic: matches!(c.projection(), Projection::Orthographic { .. }),
        }
    }

    /// The eye position.
    pub fn eye(&self) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + DVec3::new(sy * cp, sp, cy * cp) * self.distance
    }

    /// The scene camera for this orbit.
    pub fn camera(&self) -> Camera {
        let camera = if self.orthographic {
            let view_height = 2.0 * self.distance * (self.fov.to_radians() * 0.5).tan();
            Camera::orthographic(self.eye(), self.target, DVec3::Y, view_height)
        } else {
            Camera::new(self.eye(), self.target, DVec3::Y, self.fov)
        };
        camera.unwrap_or_else(|_| {
            Camera::new(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y, 40.0)
                .expect("a valid camera")
        })
    }

    /// Turns by a drag of (`dx`, `dy`) pixels.
    pub fn rotate(&mut self, dx: f64, dy: f64) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-1.55, 1.55);
    }

    /// Moves the target by a drag of (`dx`, `dy`) pixels in a view `height` pixels high.
    pub fn pan(&mut self, dx: f64, dy: f64, height: f64) {
        let forward = (self.target - self.eye()).normalize();
        let right = forward.cross(DVec3::Y).normalize();
        let up = right.cross(forward);
        let scale = self.world_per_pixel(height);
        self.target += (-right * dx + up * dy) * scale;
    }

    /// Zooms by a wheel amount (positive: closer).
    pub fn zoom(&mut self, amount: f64) {
        self.distance = (self.distance * (-amount * 0.002).exp()).clamp(1e-3, 1e4);
    }

    /// World units per pixel at the target's depth (at every depth, for an orthographic view).
    pub fn world_per_pixel(&self, height: f64) -> f64 {
        2.0 * self.distance * (self.fov.to_radians() * 0.5).tan() / height.max(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_orbit_reproduces_its_camera() {
        let c = Camera::new(
            DVec3::new(3.2, 2.4, 4.2),
            DVec3::new(0.1, 0.0, -0.2),
            DVec3::Y,
            35.0,
        )
        .unwrap();
        let o = Orbit::from_camera(&c);
        assert!((o.eye() - c.position()).length() < 1e-12);
        assert_eq!(o.camera().look_at(), c.look_at());
        let ortho = Camera::orthographic(c.position(), c.look_at(), DVec3::Y, 2.5).unwrap();
        let o = Orbit::from_camera(&ortho);
        assert!(o.orthographic);
        let Projection::Orthographic { view_height } = o.camera().projection() else {
            panic!("the orbit lost the projection")
        };
        assert!((view_height - 2.5).abs() < 1e-12);
        assert!((o.world_per_pixel(100.0) - 0.025).abs() < 1e-12);
    }
}
