//! Scene files: a camera, an image, lights, materials and objects, in TOML.
//!
//! The full reference, every key with its type, unit, default, range and error, is
//! `docs/scene-format.md`; a test holds it to the keys this parser accepts.
//!
//! ```toml
//! format = 1                   # optional; files without it are format 1
//!
//! [camera]
//! position = [0.0, 0.0, 4.0]
//! look_at = [0.0, 0.0, 0.0]
//! up = [0.0, 1.0, 0.0]        # optional
//! fov = 40.0                   # vertical field of view in degrees, optional
//! # projection = "orthographic" # with view_height = 2.0 instead of fov (world units)
//!
//! [image]                      # optional
//! width = 512
//! height = 512
//! background = [0.05, 0.05, 0.08]
//!
//! [[light]]
//! type = "point"               # or "directional", with direction = [x, y, z] towards the light
//! position = [4.0, 5.0, 6.0]
//! colour = [1.0, 1.0, 1.0]
//! intensity = 1.0
//!
//! [material.clay]
//! colour = [0.8, 0.5, 0.3]     # linear RGB
//! diffuse = 0.8
//! specular = 0.3
//! shininess = 40.0
//!
//! [[gse]]
//! material = "clay"
//! size = 0.5
//! shape = "inverse-power"      # constant | inverse-power (k) | exponential (A) | gaussian (s)
//! k = 2.0
//! bump = "ripple"              # none | ripple (amplitude, wavelength, phase)
//! amplitude = 0.05
//! wavelength = 0.2
//! points = [ { position = [-0.4, 0.0, 0.0], weight = 1.0 },
//!            { position = [0.4, 0.0, 0.0], weight = 0.7 } ]
//! # or generated: grid = { counts = [4, 4, 4], min = [-1, -1, -1], max = [1, 1, 1], weight = 1.0 }
//! #           random = { count = 100, seed = 7, min = [-1, -1, -1], max = [1, 1, 1], weights = [-0.5, 1.0] }
//!
//! [[blinn]]                    # Blinn's blobby molecule
//! threshold = 1.0
//! atoms = [ { centre = [0.0, 0.0, 0.0], radius = 1.0, blobbiness = -2.0 } ]
//!
//! [[soft]]                     # Wyvill's soft objects
//! threshold = 0.5
//! atoms = [ { centre = [0.0, 0.0, 0.0], radius = 1.0, strength = 1.0 } ]
//! ```
//!
//! Unknown keys are errors, and every error names the file, line, column and field, with what
//! is allowed: `scenes/x.toml:12:10: weight 1.5 is outside [-1, 1]`.

mod error;
mod molecule;
mod raw;
mod validate;
mod write;

pub use error::SceneError;
pub use molecule::MoleculeSource;

use crate::error::{ModelError, finite, finite_vec, within};
use crate::object::AnyField;
use glam::DVec3;
use std::path::{Path, PathBuf};

/// The scene-file format version this crate reads and writes (the `format` key). Files
/// without the key are read as this version; a newer version is refused with a message.
pub const FORMAT: i64 = 1;

/// The largest image side, and the most pixels an image may have: limits that protect the
/// machine's memory (an RGBA f32 framebuffer of 64 Mpixel is 1 GiB).
pub const MAX_IMAGE_SIDE: u32 = 16_384;
/// See [`MAX_IMAGE_SIDE`].
pub const MAX_IMAGE_PIXELS: u64 = 64 * 1024 * 1024;
/// The most objects one scene may hold.
pub const MAX_OBJECTS: usize = 256;

/// How a camera maps the scene onto the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// A pinhole: rays from the eye, spanning this vertical field of view (degrees).
    Perspective {
        /// The vertical field of view, degrees, in (0, 180).
        fov_deg: f64,
    },
    /// Parallel rays along the view direction, from the plane through the eye across it,
    /// spanning this height (world units) from the image's top to its bottom.
    Orthographic {
        /// The height of the view, world units, > 0.
        view_height: f64,
    },
}

/// A camera: where it is, what it looks at, which way is up, and its projection (a pinhole's
/// vertical field of view, or an orthographic view's height). Valid by construction: the view
/// direction and up are not parallel, fov ∈ (0°, 180°), a view height > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    position: DVec3,
    look_at: DVec3,
    up: DVec3,
    projection: Projection,
}

impl Camera {
    /// The default vertical field of view, in degrees.
    pub const DEFAULT_FOV: f64 = 40.0;

    /// A pinhole camera, refusing a look-at equal to the position, an up parallel to the view,
    /// and a field of view outside (0°, 180°).
    pub fn new(
        position: DVec3,
        look_at: DVec3,
        up: DVec3,
        fov_deg: f64,
    ) -> Result<Camera, ModelError> {
        let fov_deg = finite("fov", fov_deg)?;
        if !(fov_deg > 0.0 && fov_deg < 180.0) {
            return Err(ModelError::new(
                "fov",
                format!("{fov_deg} must lie strictly between 0 and 180 degrees"),
            ));
        }
        Camera::with(position, look_at, up, Projection::Perspective { fov_deg })
    }

    /// An orthographic camera whose view is `view_height` high, refusing what
    /// [`Camera::new`] refuses and a view height that is not a finite number > 0.
    pub fn orthographic(
        position: DVec3,
        look_at: DVec3,
        up: DVec3,
        view_height: f64,
    ) -> Result<Camera, ModelError> {
        let view_height = finite("view_height", view_height)?;
        if view_height <= 0.0 || view_height > 1e30 {
            return Err(ModelError::new(
                "view_height",
                format!("{view_height} must be greater than 0 (and at most 1e30)"),
            ));
        }
        Camera::with(
            position,
            look_at,
            up,
            Projection::Orthographic { view_height },
        )
    }

    /// The same view with another projection (validated as its constructor does).
    pub fn with_projection(&self, projection: Projection) -> Result<Camera, ModelError> {
        match projection {
            Projection::Perspective { fov_deg } => {
                Camera::new(self.position, self.look_at, self.up, fov_deg)
            }
            Projection::Orthographic { view_height } => {
                Camera::orthographic(self.position, self.look_at, self.up, view_height)
            }
        }
    }

    fn with(
        position: DVec3,
        look_at: DVec3,
        up: DVec3,
        projection: Projection,
    ) -> Result<Camera, ModelError> {
        let position = finite_vec("position", position.to_array())?;
        let look_at = finite_vec("look_at", look_at.to_array())?;
        let up = finite_vec("up", up.to_array())?;
        let view = look_at - position;
        if view.length() == 0.0 || !view.length().is_finite() {
            return Err(ModelError::new(
                "look_at",
                "must differ from the camera position",
            ));
        }
        if view.normalize().cross(up.normalize_or_zero()).length() < 1e-9 {
            return Err(ModelError::new(
                "up",
                format!("{:?} is parallel to the view direction", up.to_array()),
            ));
        }
        Ok(Camera {
            position,
            look_at,
            up,
            projection,
        })
    }

    /// The eye position.
    pub fn position(&self) -> DVec3 {
        self.position
    }

    /// The point looked at.
    pub fn look_at(&self) -> DVec3 {
        self.look_at
    }

    /// The up hint (not necessarily orthogonal to the view).
    pub fn up(&self) -> DVec3 {
        self.up
    }

    /// The projection.
    pub fn projection(&self) -> Projection {
        self.projection
    }

    /// The vertical field of view in degrees: a pinhole's own, or for an orthographic camera
    /// the angle its view height spans seen from the eye at the look-at distance (the pinhole
    /// that frames the look-at plane alike).
    pub fn fov_deg(&self) -> f64 {
        match self.projection {
            Projection::Perspective { fov_deg } => fov_deg,
            Projection::Orthographic { view_height } => {
                let d = (self.look_at - self.position).length();
                (2.0 * (0.5 * view_height / d).atan()).to_degrees()
            }
        }
    }

    /// The view height at the look-at distance: an orthographic camera's own, or the height a
    /// pinhole's field of view spans there.
    pub fn view_height(&self) -> f64 {
        match self.projection {
            Projection::Perspective { fov_deg } => {
                let d = (self.look_at - self.position).length();
                2.0 * d * (0.5 * fov_deg.to_radians()).tan()
            }
            Projection::Orthographic { view_height } => view_height,
        }
    }
}

/// Image size and background.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageSettings {
    width: u32,
    height: u32,
    background: [f64; 3],
}

impl ImageSettings {
    /// The default image: 512 × 512 on a dark blue-grey.
    pub const DEFAULT: ImageSettings = ImageSettings {
        width: 512,
        height: 512,
        background: [0.02, 0.025, 0.035],
    };

    /// Width and height in 1..=[`MAX_IMAGE_SIDE`] with at most [`MAX_IMAGE_PIXELS`] pixels;
    /// background linear RGB with finite, non-negative channels.
    pub fn new(width: i64, height: i64, background: [f64; 3]) -> Result<ImageSettings, ModelError> {
        let side = |field, v: i64| {
            if (1..=i64::from(MAX_IMAGE_SIDE)).contains(&v) {
                Ok(v as u32)
            } else {
                Err(ModelError::new(
                    field,
                    format!("{v} is outside [1, {MAX_IMAGE_SIDE}]"),
                ))
            }
        };
        let (width, height) = (side("width", width)?, side("height", height)?);
        if u64::from(width) * u64::from(height) > MAX_IMAGE_PIXELS {
            return Err(ModelError::new(
                "height",
                format!("{width} × {height} is more than the {MAX_IMAGE_PIXELS} pixels allowed"),
            ));
        }
        Ok(ImageSettings {
            width,
            height,
            background: colour("background", background)?,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Background, linear RGB.
    pub fn background(&self) -> [f64; 3] {
        self.background
    }
}

/// A colour: three finite, non-negative linear-RGB channels (above 1 is allowed for lights).
fn colour(field: &'static str, c: [f64; 3]) -> Result<[f64; 3], ModelError> {
    if c.iter().all(|x| x.is_finite() && *x >= 0.0) {
        Ok(c)
    } else {
        Err(ModelError::new(
            field,
            format!("{c:?} must have three finite channels ≥ 0"),
        ))
    }
}

/// Where a light is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// A point light at a position (no fall-off, so scenes keep their look at any scale).
    Point(DVec3),
    /// A light at infinity; the unit vector points from the scene towards the light.
    Directional(DVec3),
}

/// A light: where, what colour, how strong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    kind: LightKind,
    colour: [f64; 3],
    intensity: f64,
}

impl Light {
    /// A light; a directional light's direction is normalised and must not be zero.
    pub fn new(kind: LightKind, colour_: [f64; 3], intensity: f64) -> Result<Light, ModelError> {
        let kind = match kind {
            LightKind::Point(p) => LightKind::Point(finite_vec("position", p.to_array())?),
            LightKind::Directional(d) => {
                let d = finite_vec("direction", d.to_array())?;
                if d.length() == 0.0 {
                    return Err(ModelError::new("direction", "must not be the zero vector"));
                }
                LightKind::Directional(d.normalize())
            }
        };
        let intensity = within("intensity", intensity, 0.0, 1e6)?;
        Ok(Light {
            kind,
            colour: colour("colour", colour_)?,
            intensity,
        })
    }

    /// Where the light is.
    pub fn kind(&self) -> LightKind {
        self.kind
    }

    /// Its colour, linear RGB.
    pub fn colour(&self) -> [f64; 3] {
        self.colour
    }

    /// Its intensity (a multiplier on the colour).
    pub fn intensity(&self) -> f64 {
        self.intensity
    }

    /// The scene's light when a file gives none: white, from the upper left behind the camera.
    pub fn default_for(camera: &Camera) -> Light {
        let view = (camera.look_at - camera.position).normalize();
        let right = view.cross(camera.up).normalize();
        let up = right.cross(view);
        let dir = (-view + up * 0.8 - right * 0.6).normalize();
        Light {
            kind: LightKind::Directional(dir),
            colour: [1.0; 3],
            intensity: 1.0,
        }
    }
}

/// A Lambert + Blinn-Phong material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    name: String,
    colour: [f64; 3],
    ambient: f64,
    diffuse: f64,
    specular: f64,
    shininess: f64,
}

impl Material {
    /// A material; colour channels and the ambient, diffuse and specular coefficients in
    /// [0, 1], shininess in [1, 10 000].
    pub fn new(
        name: impl Into<String>,
        colour_: [f64; 3],
        ambient: f64,
        diffuse: f64,
        specular: f64,
        shininess: f64,
    ) -> Result<Material, ModelError> {
        let c = colour("colour", colour_)?;
        if c.iter().any(|&x| x > 1.0) {
            return Err(ModelError::new(
                "colour",
                format!("{c:?} must have channels in [0, 1]"),
            ));
        }
        Ok(Material {
            name: name.into(),
            colour: c,
            ambient: within("ambient", ambient, 0.0, 1.0)?,
            diffuse: within("diffuse", diffuse, 0.0, 1.0)?,
            specular: within("specular", specular, 0.0, 1.0)?,
            shininess: within("shininess", shininess, 1.0, 10_000.0)?,
        })
    }

    /// The material objects get when they name none.
    pub fn default_material() -> Material {
        Material {
            name: "default".into(),
            colour: [0.75, 0.72, 0.68],
            ambient: 0.08,
            diffuse: 0.85,
            specular: 0.35,
            shininess: 48.0,
        }
    }

    /// The name scene files refer to it by.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Albedo, linear RGB.
    pub fn colour(&self) -> [f64; 3] {
        self.colour
    }

    /// Ambient coefficient.
    pub fn ambient(&self) -> f64 {
        self.ambient
    }

    /// Lambert coefficient.
    pub fn diffuse(&self) -> f64 {
        self.diffuse
    }

    /// Blinn-Phong coefficient.
    pub fn specular(&self) -> f64 {
        self.specular
    }

    /// Blinn-Phong exponent.
    pub fn shininess(&self) -> f64 {
        self.shininess
    }
}

/// One object: a field and the index of its material in [`Scene::materials`].
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// An optional name, shown by the viewer.
    pub name: Option<String>,
    /// The field.
    pub field: AnyField,
    /// Index into the scene's materials.
    pub material: usize,
    /// The molecule file its atoms came from, if they did (what saving writes back).
    pub source: Option<MoleculeSource>,
}

/// A validated scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Image size and background.
    pub image: ImageSettings,
    /// The lights (at least one: a default light is added when a file gives none).
    pub lights: Vec<Light>,
    /// The materials; index 0 is always the default material.
    pub materials: Vec<Material>,
    /// The objects (at least one).
    pub objects: Vec<Object>,
}

impl Scene {
    /// Reads and validates a scene file — or, for a molecule file (`.pdb`, `.ent`, `.cif`,
    /// `.mmcif`), the scene [`Scene::for_molecule`] makes of it.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        if is_molecule_file(path) {
            return Scene::for_molecule(path);
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::file(path, format!("cannot be read: {e}")))?;
        Scene::parse(&text, path)
    }

    /// A molecule file as a scene: one `[[blob]]` object of its atoms with the family's
    /// defaults (POV-Ray's blob, radius 2·r_vdW, strength 1, threshold 0.6; hydrogens and
    /// waters left out), the default camera framing it and the default light.
    pub fn for_molecule(path: &Path) -> Result<Scene, SceneError> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        // Parsed as if the scene sat beside the file, so that the name resolves to it.
        let text = format!("[[blob]]\npdb = {}\n", toml::Value::String(name));
        Scene::parse(&text, path)
    }

    /// Validates scene text; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Scene, SceneError> {
        validate::parse(text, file)
    }

    /// The scene as TOML text that [`Scene::parse`] reads back to an equal scene. Generated
    /// points are written out one by one. `file` names the scene in the (unexpected) error.
    pub fn to_toml(&self, file: &Path) -> Result<String, SceneError> {
        write::to_toml(self)
            .map_err(|e| SceneError::file(file, format!("cannot be written as TOML: {e}")))
    }

    /// Writes the scene to `path` atomically: to a temporary file beside it, then renamed, so
    /// a failed save never leaves half a scene where a good one was. A molecule file's name is
    /// refused: the scene would overwrite the molecule it refers to.
    pub fn save(&self, path: &Path) -> Result<(), SceneError> {
        if is_molecule_file(path) {
            return Err(SceneError::file(
                path,
                "is a molecule file: save the scene as .toml (it refers to the molecule)",
            ));
        }
        let text = self.to_toml(path)?;
        let tmp = temp_path(path);
        let result = std::fs::write(&tmp, text).and_then(|_| std::fs::rename(&tmp, path));
        result.map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            SceneError::file(path, format!("cannot be written: {e}"))
        })
    }

    /// The material of an object (the default material for an index out of range).
    pub fn material_of(&self, object: &Object) -> &Material {
        self.materials
            .get(object.material)
            .unwrap_or(&self.materials[0])
    }
}

/// Whether `path` names a molecule file by its extension.
pub fn is_molecule_file(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| {
        ["pdb", "ent", "cif", "mmcif"]
            .iter()
            .any(|m| e.eq_ignore_ascii_case(m))
    })
}

/// `dir/.name.tmp-<pid>` beside `path`: same file system, so the rename is atomic.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}
