//! # gse-core
//!
//! The model layer of GSE: everything the renderer and the viewer need to know about a shape,
//! and nothing about pixels. It sits on `gse-interval` and under `gse-render`.
//!
//! - [`GseModel`]: gravity points, weights, size, shape and bump functions (SPEC §1), valid by
//!   construction; [`BlinnBlobs`] and [`SoftObjects`], the classic blob fields (SPEC §2).
//! - [`Field`]: point value, gradient, sound enclosures of (F, F') over a ray segment, and a
//!   bounding volume. Each field's formula is written once over [`gse_interval::Real`].
//! - [`scene`]: TOML scene files — camera, image, lights, materials, objects — parsed with
//!   errors that name the file, line, column and field.
//!
//! ```
//! use gse_core::{Field, GravityPoint, GseModel, ShapeFn, BumpFn, Ray};
//! use glam::DVec3;
//! use gse_interval::Interval;
//!
//! // One gravity point is a sphere of radius d.
//! let p = GravityPoint::new(DVec3::ZERO, 1.0)?;
//! let sphere = GseModel::new(vec![p], 0.5, ShapeFn::CONSTANT, BumpFn::None)?;
//! assert!(sphere.value(DVec3::new(0.5, 0.0, 0.0)).abs() < 1e-12);
//!
//! // Along the x axis from x = -2, the segment t ∈ [0, 1] cannot hold the surface: 0 ∉ F(T).
//! let ray = Ray::new(DVec3::new(-2.0, 0.0, 0.0), DVec3::X);
//! let e = sphere.enclose(&ray, Interval::new(0.0, 1.0)?);
//! assert!(e.f.lo() > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod atoms;
pub mod ball_tree;
pub mod beam;
mod blinn;
pub mod blob_balls;
pub mod bounds;
mod cell_bounds;
pub mod cell_sums;
mod compact;
pub mod distance;
pub mod engine;
mod error;
pub mod field;
mod gse;
mod model;
pub mod molecule;
mod object;
mod ray;
pub mod rng;
pub mod scene;
mod shells;
mod tight_balls;

pub use blinn::{BlinnAtom, BlinnBlobs, CutOff, MAX_BLINN_ATOMS};
pub use bounds::{Ball, Bounds};
pub use compact::{
    BlobAtom, CompactAtom, CompactBlobs, Falloff, MAX_COMPACT_ATOMS, PovBlob, PovRay, SoftAtom,
    SoftObjects, Wyvill,
};
pub use engine::{FrustumSlab, Pencil, RootFn, RootKind};
pub use error::ModelError;
pub use field::{Enclosure, Field};
pub use gse::far_field_ball;
pub use model::{BumpFn, GravityPoint, GseModel, MAX_POINTS, Ripple, ShapeFamily, ShapeFn};
pub use object::AnyField;
pub use ray::Ray;
