//! The camera: a look-at frame and a projection — a pinhole's vertical field of view, or an
//! orthographic view's height — with primary rays through pixel centres for any image size and
//! aspect.

use glam::DVec3;
use gse_core::Ray;
use gse_core::beam::Cone;
use gse_core::scene::{Camera as CameraSpec, Projection};

/// A camera fixed to an image size.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    /// Half the view's extent: in tan units of the image plane at distance 1 for a pinhole, in
    /// world units for an orthographic view.
    half_height: f64,
    half_width: f64,
    orthographic: bool,
    width: u32,
    height: u32,
}

impl Camera {
    /// The camera of a scene for a `width × height` image.
    pub fn new(spec: &CameraSpec, width: u32, height: u32) -> Camera {
        let forward = (spec.look_at() - spec.position()).normalize();
        let right = forward.cross(spec.up()).normalize();
        let up = right.cross(forward);
        let (half_height, orthographic) = match spec.projection() {
            Projection::Perspective { fov_deg } => ((fov_deg.to_radians() * 0.5).tan(), false),
            Projection::Orthographic { view_height } => (0.5 * view_height, true),
        };
        let half_width = half_height * f64::from(width) / f64::from(height);
        Camera {
            eye: spec.position(),
            forward,
            right,
            up,
            half_height,
            half_width,
            orthographic,
            width,
            height,
        }
    }

    /// The image width.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// The image height.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The eye position (for an orthographic camera, the centre of the plane its rays start
    /// from).
    pub fn eye(&self) -> DVec3 {
        self.eye
    }

    /// The unit view direction.
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// The ray through image position (`x`, `y`) in pixels, from the top-left corner; pixel
    /// (i, j) has its centre at (i + 0.5, j + 0.5). The direction is a unit vector, so t is a
    /// distance. An orthographic camera's rays all run along the view direction, from the
    /// plane through the eye across it.
    pub fn ray(&self, x: f64, y: f64) -> Ray {
        let u = (2.0 * x / f64::from(self.width) - 1.0) * self.half_width;
        let v = (1.0 - 2.0 * y / f64::from(self.height)) * self.half_height;
        if self.orthographic {
            return Ray::new(self.eye + self.right * u + self.up * v, self.forward);
        }
        let dir = (self.forward + self.right * u + self.up * v).normalize();
        Ray::new(self.eye, dir)
    }

    /// The cone that holds every primary ray through the image rectangle from (`x0`, `y0`) to
    /// (`x1`, `y1`) (pixels), built from the rays through its corners: for a pinhole, around
    /// the ray through the rectangle's centre and as wide as the corner rays — which holds the
    /// rays between them, as the image plane cuts the set of directions within an angle of the
    /// axis in a convex set; for an orthographic view, the parallel rays from within the ball
    /// around the corners' origins (which holds the rectangle between them). `None` where a
    /// cone would be too wide to cull.
    pub fn cone(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> Option<Cone> {
        let corners = [(x0, y0), (x1, y0), (x0, y1), (x1, y1)].map(|(x, y)| self.ray(x, y));
        if self.orthographic {
            return Cone::around_rays(&corners.map(|r| r.origin), &corners.map(|r| r.dir));
        }
        let axis = self.ray(0.5 * (x0 + x1), 0.5 * (y0 + y1)).dir;
        Cone::around(self.eye, axis, &corners.map(|r| r.dir))
    }

    /// The ray through the centre of pixel (`i`, `j`).
    pub fn pixel_ray(&self, i: u32, j: u32) -> Ray {
        self.ray(f64::from(i) + 0.5, f64::from(j) + 0.5)
    }

    /// Where a world point lands on the image, in pixels (None behind the camera).
    pub fn project(&self, p: DVec3) -> Option<(f64, f64)> {
        let rel = p - self.eye;
        let z = rel.dot(self.forward);
        let (u, v) = if self.orthographic {
            (rel.dot(self.right), rel.dot(self.up))
        } else {
            if z <= 1e-9 {
                return None;
            }
            (rel.dot(self.right) / z, rel.dot(self.up) / z)
        };
        let (u, v) = (u / self.half_width, v / self.half_height);
        Some((
            (u + 1.0) * 0.5 * f64::from(self.width),
            (1.0 - v) * 0.5 * f64::from(self.height),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_centre_pixel_looks_forward_and_projection_inverts_rays() {
        let spec = CameraSpec::new(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y, 40.0).unwrap();
        let cam = Camera::new(&spec, 200, 100);
        let r = cam.ray(100.0, 50.0);
        assert!((r.dir - DVec3::NEG_Z).length() < 1e-12);
        let p = cam.ray(37.0, 81.0).at(3.0);
        let (x, y) = cam.project(p).unwrap();
        assert!((x - 37.0).abs() < 1e-9 && (y - 81.0).abs() < 1e-9);
    }

    #[test]
    fn orthographic_rays_are_parallel_and_span_the_view_height() {
        let spec = CameraSpec::orthographic(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y, 3.0)
            .unwrap();
        let cam = Camera::new(&spec, 200, 100);
        let (top, bottom) = (cam.ray(100.0, 0.0), cam.ray(100.0, 100.0));
        assert_eq!(top.dir, DVec3::NEG_Z);
        assert_eq!(bottom.dir, DVec3::NEG_Z);
        assert!((top.origin.y - 1.5).abs() < 1e-12 && (bottom.origin.y + 1.5).abs() < 1e-12);
        let left = cam.ray(0.0, 50.0);
        assert!(
            (left.origin.x + 3.0).abs() < 1e-12,
            "the aspect widens the view"
        );
        let p = cam.ray(37.0, 81.0).at(3.0);
        let (x, y) = cam.project(p).unwrap();
        assert!((x - 37.0).abs() < 1e-9 && (y - 81.0).abs() < 1e-9);
        // A tile's cone holds every ray of the tile, corners and centre.
        let cone = cam.cone(16.0, 32.0, 32.0, 48.0).unwrap();
        for (x, y) in [(16.0, 32.0), (32.0, 48.0), (24.5, 40.5), (16.0, 48.0)] {
            assert!(cone.holds(&cam.ray(x, y)), "({x}, {y})");
        }
        assert!(!cone.holds(&cam.ray(40.0, 40.0)));
    }
}
