//! From the scene file as written (`raw`) to a validated [`Scene`], with every error placed at
//! the value that caused it.

use super::molecule::{self, MoleculeSource};
use super::raw::*;
use super::{
    Camera, ImageSettings, Light, LightKind, MAX_OBJECTS, Material, Object, Scene, SceneError,
};
use crate::blinn::{BlinnAtom, BlinnBlobs};
use crate::compact::{CompactAtom, CompactBlobs, Falloff};
use crate::error::ModelError;
use crate::model::{BumpFn, GravityPoint, GseModel, MAX_POINTS, Ripple, ShapeFamily, ShapeFn};
use crate::object::AnyField;
use crate::rng::SplitMix64;
use glam::DVec3;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

type Span = Range<usize>;

/// The file being validated, for placing errors.
struct Ctx<'a> {
    file: &'a Path,
    text: &'a str,
}

impl Ctx<'_> {
    fn err(&self, span: Span, message: impl Into<String>) -> SceneError {
        SceneError::at(self.file, self.text, Some(span), message)
    }

    /// A model result, its error placed at the span of the field it names (or `fallback`).
    fn check<T>(
        &self,
        r: Result<T, ModelError>,
        spans: &[(&str, Option<Span>)],
        fallback: &Span,
    ) -> Result<T, SceneError> {
        r.map_err(|e| {
            let span = spans
                .iter()
                .find(|(name, _)| *name == e.field)
                .and_then(|(_, s)| s.clone())
                .unwrap_or_else(|| fallback.clone());
            self.err(span, e.to_string())
        })
    }
}

fn span_of<T>(v: &Option<Spanned<T>>) -> Option<Span> {
    v.as_ref().map(|s| s.span())
}

fn value_or<T: Copy>(v: &Option<Spanned<T>>, default: T) -> T {
    v.as_ref().map_or(default, |s| *s.get_ref())
}

pub fn parse(text: &str, file: &Path) -> Result<Scene, SceneError> {
    let cx = Ctx { file, text };
    let raw: RawScene = toml::from_str(text)
        .map_err(|e| SceneError::at(file, text, e.span(), e.message().trim_end().to_string()))?;

    if let Some(f) = &raw.format {
        let v = *f.get_ref();
        if v != super::FORMAT {
            let why = if v > super::FORMAT {
                format!(
                    "format {v} is newer than this gse reads (format {}): update gse to read it",
                    super::FORMAT
                )
            } else {
                format!(
                    "format {v} is not a format version (this gse reads format {})",
                    super::FORMAT
                )
            };
            return Err(cx.err(f.span(), why));
        }
    }
    // Without a [camera], a default one frames the objects, if they come from molecule files.
    let given_camera = raw.camera.as_ref().map(|c| camera(&cx, c)).transpose()?;
    let image = match &raw.image {
        None => ImageSettings::DEFAULT,
        Some(img) => {
            let d = ImageSettings::DEFAULT;
            let spans = [
                ("width", span_of(&img.width)),
                ("height", span_of(&img.height).or(span_of(&img.width))),
                ("background", span_of(&img.background)),
            ];
            let r = ImageSettings::new(
                value_or(&img.width, i64::from(d.width())),
                value_or(&img.height, i64::from(d.height())),
                value_or(&img.background, d.background()),
            );
            cx.check(r, &spans, &raw.camera.as_ref().map_or(0..0, |c| c.span()))?
        }
    };
    let mut lights = raw
        .lights
        .iter()
        .map(|l| light(&cx, l))
        .collect::<Result<Vec<_>, _>>()?;
    let mut materials = vec![Material::default_material()];
    for (name, m) in &raw.materials {
        materials.push(material(&cx, name, m)?);
    }
    let index: BTreeMap<&str, usize> = materials
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, m)| (m.name(), i))
        .collect();
    let material_ref = |m: &Option<Spanned<String>>| -> Result<usize, SceneError> {
        let Some(m) = m else { return Ok(0) };
        index.get(m.get_ref().as_str()).copied().ok_or_else(|| {
            let known: Vec<&str> = index.keys().copied().collect();
            let known = if known.is_empty() {
                "none are defined".to_string()
            } else {
                format!("defined: {}", known.join(", "))
            };
            cx.err(
                m.span(),
                format!("material \"{}\" is not defined ({known})", m.get_ref()),
            )
        })
    };

    let count = raw.gse.len() + raw.blinn.len() + raw.soft.len() + raw.blob.len();
    if count == 0 {
        return Err(SceneError::file(
            file,
            "has no objects: add a [[gse]], [[blinn]], [[soft]] or [[blob]] table",
        ));
    }
    if count > MAX_OBJECTS {
        return Err(SceneError::file(
            file,
            format!("has {count} objects; at most {MAX_OBJECTS} are allowed"),
        ));
    }
    let mut objects = Vec::with_capacity(count);
    for g in &raw.gse {
        let field = AnyField::Gse(gse(&cx, g)?);
        objects.push(Object {
            name: g.get_ref().name.clone(),
            field,
            material: material_ref(&g.get_ref().material)?,
            source: None,
        });
    }
    for b in &raw.blinn {
        let (field, source) = blinn(&cx, b)?;
        objects.push(Object {
            name: b.get_ref().name.clone(),
            field: AnyField::Blinn(field),
            material: material_ref(&b.get_ref().material)?,
            source,
        });
    }
    let soft = raw.soft.iter().map(|s| {
        let made = compact(&cx, s, &molecule::SOFT);
        (s, made.map(|(f, src)| (AnyField::Soft(f), src)))
    });
    let blob = raw.blob.iter().map(|s| {
        let made = compact(&cx, s, &molecule::BLOB);
        (s, made.map(|(f, src)| (AnyField::Blob(f), src)))
    });
    for (s, made) in soft.chain(blob) {
        let (field, source) = made?;
        objects.push(Object {
            name: s.get_ref().name.clone(),
            field,
            material: material_ref(&s.get_ref().material)?,
            source,
        });
    }
    let camera = match given_camera {
        Some(c) => c,
        None if objects.iter().any(|o| o.source.is_some()) => molecule::framing_camera(&objects)
            .map_err(|e| SceneError::file(file, format!("no default camera frames it: {e}")))?,
        None => return Err(SceneError::file(file, "missing field `camera`")),
    };
    if lights.is_empty() {
        lights.push(Light::default_for(&camera));
    }
    Ok(Scene {
        camera,
        image,
        lights,
        materials,
        objects,
    })
}

fn camera(cx: &Ctx, c: &Spanned<RawCamera>) -> Result<Camera, SceneError> {
    let r = c.get_ref();
    let spans = [
        ("position", Some(r.position.span())),
        ("look_at", Some(r.look_at.span())),
        ("up", span_of(&r.up)),
        ("fov", span_of(&r.fov)),
        ("view_height", span_of(&r.view_height)),
    ];
    let position = DVec3::from_array(*r.position.get_ref());
    let look_at = DVec3::from_array(*r.look_at.get_ref());
    let up = DVec3::from_array(value_or(&r.up, [0.0, 1.0, 0.0]));
    let orthographic = match &r.projection {
        None => false,
        Some(p) => match p.get_ref().as_str() {
            "perspective" => false,
            "orthographic" => true,
            other => {
                return Err(cx.err(
                    p.span(),
                    format!("projection \"{other}\" is not one of perspective, orthographic"),
                ));
            }
        },
    };
    let cam = if orthographic {
        if let Some(f) = &r.fov {
            return Err(cx.err(
                f.span(),
                "fov is not used by an orthographic camera (it has view_height)",
            ));
        }
        // By default the height a pinhole of the default field of view sees at the look-at
        // point, so that switching the projection keeps the subject's size.
        let distance = (look_at - position).length();
        let default = 2.0 * distance * (0.5 * Camera::DEFAULT_FOV.to_radians()).tan();
        Camera::orthographic(position, look_at, up, value_or(&r.view_height, default))
    } else {
        if let Some(h) = &r.view_height {
            return Err(cx.err(
                h.span(),
                "view_height is only used with projection = \"orthographic\"",
            ));
        }
        Camera::new(position, look_at, up, value_or(&r.fov, Camera::DEFAULT_FOV))
    };
    cx.check(cam, &spans, &c.span())
}

fn light(cx: &Ctx, l: &Spanned<RawLight>) -> Result<Light, SceneError> {
    let r = l.get_ref();
    let kind = match r.kind.get_ref().as_str() {
        "point" => {
            if let Some(d) = &r.direction {
                return Err(cx.err(
                    d.span(),
                    "direction is not used by a point light (it has a position)",
                ));
            }
            let p = r
                .position
                .as_ref()
                .ok_or_else(|| cx.err(l.span(), "a point light needs position = [x, y, z]"))?;
            LightKind::Point(DVec3::from_array(*p.get_ref()))
        }
        "directional" => {
            if let Some(p) = &r.position {
                return Err(cx.err(
                    p.span(),
                    "position is not used by a directional light (it has a direction)",
                ));
            }
            let d = r.direction.as_ref().ok_or_else(|| {
                cx.err(
                    l.span(),
                    "a directional light needs direction = [x, y, z] (towards the light)",
                )
            })?;
            LightKind::Directional(DVec3::from_array(*d.get_ref()))
        }
        other => {
            return Err(cx.err(
                r.kind.span(),
                format!("type \"{other}\" is not a light type (point, directional)"),
            ));
        }
    };
    let spans = [
        ("position", span_of(&r.position)),
        ("direction", span_of(&r.direction)),
        ("colour", span_of(&r.colour)),
        ("intensity", span_of(&r.intensity)),
    ];
    cx.check(
        Light::new(
            kind,
            value_or(&r.colour, [1.0; 3]),
            value_or(&r.intensity, 1.0),
        ),
        &spans,
        &l.span(),
    )
}

fn material(cx: &Ctx, name: &str, m: &Spanned<RawMaterial>) -> Result<Material, SceneError> {
    let r = m.get_ref();
    let d = Material::default_material();
    let spans = [
        ("colour", span_of(&r.colour)),
        ("ambient", span_of(&r.ambient)),
        ("diffuse", span_of(&r.diffuse)),
        ("specular", span_of(&r.specular)),
        ("shininess", span_of(&r.shininess)),
    ];
    let mat = Material::new(
        name,
        value_or(&r.colour, d.colour()),
        value_or(&r.ambient, d.ambient()),
        value_or(&r.diffuse, d.diffuse()),
        value_or(&r.specular, d.specular()),
        value_or(&r.shininess, d.shininess()),
    );
    cx.check(mat, &spans, &m.span())
}

fn shape(cx: &Ctx, g: &RawGse, table: &Span) -> Result<ShapeFn, SceneError> {
    let family = match &g.shape {
        None => ShapeFamily::InversePower,
        Some(s) => ShapeFamily::from_name(s.get_ref()).ok_or_else(|| {
            let names: Vec<&str> = ShapeFamily::ALL.iter().map(|f| f.name()).collect();
            cx.err(
                s.span(),
                format!(
                    "shape \"{}\" is not one of {}",
                    s.get_ref(),
                    names.join(", ")
                ),
            )
        })?,
    };
    let given = [("k", &g.k), ("A", &g.a), ("s", &g.s)];
    let mut param = family.default_parameter();
    for (name, value) in given {
        let Some(v) = value else { continue };
        if family.parameter() == Some(name) {
            param = *v.get_ref();
        } else {
            let takes = family
                .parameter()
                .map_or("no parameter".to_string(), |p| format!("it takes {p}"));
            return Err(cx.err(
                v.span(),
                format!(
                    "{name} is not a parameter of shape {} ({takes})",
                    family.name()
                ),
            ));
        }
    }
    let spans = [
        ("k", span_of(&g.k)),
        ("A", span_of(&g.a)),
        ("s", span_of(&g.s)),
    ];
    let fallback = g.shape.as_ref().map_or(table.clone(), |s| s.span());
    cx.check(ShapeFn::new(family, param), &spans, &fallback)
}

fn bump(cx: &Ctx, g: &RawGse, table: &Span) -> Result<BumpFn, SceneError> {
    let params = [
        ("amplitude", &g.amplitude),
        ("wavelength", &g.wavelength),
        ("phase", &g.phase),
    ];
    match g.bump.as_ref().map(|b| b.get_ref().as_str()) {
        None | Some("none") => {
            if let Some((name, Some(v))) = params.iter().find(|(_, v)| v.is_some()) {
                return Err(cx.err(v.span(), format!("{name} needs bump = \"ripple\"")));
            }
            Ok(BumpFn::None)
        }
        Some("ripple") => {
            let span = g.bump.as_ref().map_or(table.clone(), |b| b.span());
            let need = |v: &Option<Spanned<f64>>, name: &str| {
                v.as_ref()
                    .map(|v| *v.get_ref())
                    .ok_or_else(|| cx.err(span.clone(), format!("bump \"ripple\" needs {name}")))
            };
            let r = Ripple::new(
                need(&g.amplitude, "amplitude")?,
                need(&g.wavelength, "wavelength")?,
                value_or(&g.phase, 0.0),
            );
            let spans = params.map(|(n, v)| (n, span_of(v)));
            Ok(BumpFn::Ripple(cx.check(r, &spans, &span)?))
        }
        Some(other) => Err(cx.err(
            g.bump.as_ref().map_or(table.clone(), |b| b.span()),
            format!("bump \"{other}\" is not one of none, ripple"),
        )),
    }
}

fn gse(cx: &Ctx, g: &Spanned<RawGse>) -> Result<GseModel, SceneError> {
    let table = g.span();
    let r = g.get_ref();
    let shape = shape(cx, r, &table)?;
    let bump = bump(cx, r, &table)?;
    let mut points = Vec::new();
    if let Some(list) = &r.points {
        if list.get_ref().is_empty() && r.grid.is_none() && r.random.is_none() {
            return Err(cx.err(
                list.span(),
                "points is empty: a model needs at least one gravity point",
            ));
        }
        if list.get_ref().len() > MAX_POINTS {
            return Err(cx.err(
                list.span(),
                format!(
                    "points has {} gravity points; at most {MAX_POINTS} are allowed",
                    list.get_ref().len()
                ),
            ));
        }
        for p in list.get_ref() {
            let pr = p.get_ref();
            let spans = [
                ("position", Some(pr.position.span())),
                ("weight", Some(pr.weight.span())),
            ];
            points.push(cx.check(
                GravityPoint::new(
                    DVec3::from_array(*pr.position.get_ref()),
                    *pr.weight.get_ref(),
                ),
                &spans,
                &p.span(),
            )?);
        }
    }
    if let Some(grid) = &r.grid {
        grid_points(cx, grid, &mut points)?;
    }
    if let Some(random) = &r.random {
        random_points(cx, random, &mut points)?;
    }
    if points.is_empty() {
        return Err(cx.err(
            table,
            "points: none given; add points = [...], grid = {...} or random = {...}",
        ));
    }
    let points_span = r
        .points
        .as_ref()
        .map(|p| p.span())
        .or(r.grid.as_ref().map(|g| g.span()))
        .or(r.random.as_ref().map(|g| g.span()));
    let spans = [
        ("size", Some(r.size.span())),
        ("points", points_span.clone()),
        ("weight", points_span.clone()),
        ("position", points_span),
    ];
    cx.check(
        GseModel::new(points, *r.size.get_ref(), shape, bump),
        &spans,
        &table,
    )
}

/// Checks that a generator adds at most `count` points to `have` without exceeding the limit.
fn room_for(cx: &Ctx, span: Span, have: usize, count: i64) -> Result<usize, SceneError> {
    if count < 1 || have as i64 + count > MAX_POINTS as i64 {
        return Err(cx.err(
            span,
            format!("gives {count} gravity points; a model may have 1 to {MAX_POINTS} in all"),
        ));
    }
    Ok(count as usize)
}

fn grid_points(
    cx: &Ctx,
    grid: &Spanned<RawGrid>,
    out: &mut Vec<GravityPoint>,
) -> Result<(), SceneError> {
    let g = grid.get_ref();
    let c = *g.counts.get_ref();
    if c.iter().any(|&n| !(1..=MAX_POINTS as i64).contains(&n)) {
        return Err(cx.err(
            g.counts.span(),
            format!("counts {c:?} must each lie in [1, {MAX_POINTS}]"),
        ));
    }
    room_for(cx, g.counts.span(), out.len(), c[0] * c[1] * c[2])?;
    let (lo, hi) = (
        DVec3::from_array(*g.min.get_ref()),
        DVec3::from_array(*g.max.get_ref()),
    );
    let weight = value_or(&g.weight, 1.0);
    let at = |i: i64, n: i64, a: f64, b: f64| {
        if n == 1 {
            0.5 * (a + b)
        } else {
            a + (b - a) * i as f64 / (n - 1) as f64
        }
    };
    for ix in 0..c[0] {
        for iy in 0..c[1] {
            for iz in 0..c[2] {
                let p = DVec3::new(
                    at(ix, c[0], lo.x, hi.x),
                    at(iy, c[1], lo.y, hi.y),
                    at(iz, c[2], lo.z, hi.z),
                );
                let spans = [
                    ("position", Some(g.min.span())),
                    ("weight", span_of(&g.weight)),
                ];
                out.push(cx.check(GravityPoint::new(p, weight), &spans, &grid.span())?);
            }
        }
    }
    Ok(())
}

fn random_points(
    cx: &Ctx,
    random: &Spanned<RawRandom>,
    out: &mut Vec<GravityPoint>,
) -> Result<(), SceneError> {
    let g = random.get_ref();
    let count = room_for(cx, g.count.span(), out.len(), *g.count.get_ref())?;
    let seed = *g.seed.get_ref();
    if seed < 0 {
        return Err(cx.err(g.seed.span(), format!("seed {seed} must be ≥ 0")));
    }
    let [wl, wh] = value_or(&g.weights, [1.0, 1.0]);
    let wspan = span_of(&g.weights).unwrap_or(random.span());
    if !(wl <= wh && (-1.0..=1.0).contains(&wl) && (-1.0..=1.0).contains(&wh)) {
        return Err(cx.err(
            wspan,
            format!("weights [{wl}, {wh}] must be a range [lo, hi] within [-1, 1]"),
        ));
    }
    let (lo, hi) = (
        DVec3::from_array(*g.min.get_ref()),
        DVec3::from_array(*g.max.get_ref()),
    );
    let mut rng = SplitMix64::new(seed as u64);
    for _ in 0..count {
        let p = DVec3::new(
            rng.range(lo.x, hi.x),
            rng.range(lo.y, hi.y),
            rng.range(lo.z, hi.z),
        );
        let w = rng.range(wl, wh);
        let spans = [
            ("position", Some(g.min.span())),
            ("weight", Some(wspan.clone())),
        ];
        out.push(cx.check(GravityPoint::new(p, w), &spans, &random.span())?);
    }
    Ok(())
}

/// Each atom of a blob field's list, built by `make` (which also names the fields its errors
/// may point at), with errors placed at the field or else at the atom.
fn atom_list<R, A>(
    cx: &Ctx,
    list: &[Spanned<R>],
    make: impl Fn(&R) -> (Result<A, ModelError>, [(&'static str, Option<Span>); 3]),
) -> Result<Vec<A>, SceneError> {
    let mut atoms = Vec::with_capacity(list.len().min(MAX_POINTS));
    for a in list {
        let (atom, spans) = make(a.get_ref());
        atoms.push(cx.check(atom, &spans, &a.span())?);
    }
    Ok(atoms)
}

/// Where an object's atoms come from: its `atoms` list, or a molecule file (each atom's centre
/// and radius, and the file's source).
enum AtomsFrom<'a, R> {
    List(&'a Spanned<Vec<Spanned<R>>>),
    Molecule(Vec<(DVec3, f64)>, MoleculeSource),
}

/// The keys a blob table has for its atoms: `atoms`, or `pdb` with `molecule` and the
/// per-atom value `per_atom` (named `per_atom_key`), which only a molecule file may have.
struct AtomKeys<'a, R> {
    table: Span,
    atoms: &'a Option<Spanned<Vec<Spanned<R>>>>,
    pdb: &'a Option<Spanned<String>>,
    molecule: &'a Option<Spanned<RawMolecule>>,
    per_atom: &'a Option<SNum>,
    per_atom_key: &'static str,
    colour: &'a Option<Spanned<String>>,
}

/// Exactly one of `atoms` and `pdb` (see [`AtomKeys`]).
fn atoms_from<'a, R>(
    cx: &Ctx,
    k: AtomKeys<'a, R>,
    defaults: &molecule::Defaults,
) -> Result<AtomsFrom<'a, R>, SceneError> {
    match (k.atoms, k.pdb) {
        (Some(_), Some(p)) => Err(cx.err(p.span(), "pdb: give either atoms or pdb, not both")),
        (None, None) => Err(cx.err(k.table, "needs atoms = [...], or pdb = a molecule file")),
        (Some(list), None) => {
            if let Some(m) = k.molecule {
                return Err(cx.err(m.span(), "molecule is for a molecule file: add pdb = …"));
            }
            if let Some(c) = k.colour {
                return Err(cx.err(
                    c.span(),
                    "colour is for a molecule file (pdb); other objects take their material's",
                ));
            }
            if let Some(v) = k.per_atom {
                return Err(cx.err(
                    v.span(),
                    format!(
                        "{} is for a molecule file (pdb); give each atom its own",
                        k.per_atom_key
                    ),
                ));
            }
            Ok(AtomsFrom::List(list))
        }
        (None, Some(pdb)) => {
            let per_atom = k.per_atom.as_ref().map(|v| *v.get_ref());
            let (atoms, source) = molecule::load(
                cx.file,
                cx.text,
                pdb,
                k.molecule.as_ref(),
                k.colour.as_ref(),
                per_atom,
                defaults,
            )?;
            Ok(AtomsFrom::Molecule(atoms, source))
        }
    }
}

fn blinn(
    cx: &Ctx,
    b: &Spanned<RawBlinn>,
) -> Result<(BlinnBlobs, Option<MoleculeSource>), SceneError> {
    let r = b.get_ref();
    let keys = AtomKeys {
        table: b.span(),
        atoms: &r.atoms,
        pdb: &r.pdb,
        molecule: &r.molecule,
        per_atom: &r.blobbiness,
        per_atom_key: "blobbiness",
        colour: &r.colour,
    };
    let d = &molecule::BLINN;
    let (atoms, source) = match atoms_from(cx, keys, d)? {
        AtomsFrom::List(list) => (
            atom_list(cx, list.get_ref(), |ar: &RawBlinnAtom| {
                let atom = BlinnAtom::new(
                    DVec3::from_array(*ar.centre.get_ref()),
                    *ar.radius.get_ref(),
                    *ar.blobbiness.get_ref(),
                );
                let spans = [
                    ("centre", Some(ar.centre.span())),
                    ("radius", Some(ar.radius.span())),
                    ("blobbiness", Some(ar.blobbiness.span())),
                ];
                (atom, spans)
            })?,
            None,
        ),
        AtomsFrom::Molecule(atoms, source) => {
            let blobbiness = source.per_atom.unwrap_or(d.per_atom);
            let spans = [("blobbiness", span_of(&r.blobbiness))];
            let atoms = atoms
                .into_iter()
                .map(|(c, radius)| {
                    cx.check(BlinnAtom::new(c, radius, blobbiness), &spans, &b.span())
                })
                .collect::<Result<Vec<_>, _>>()?;
            (atoms, Some(source))
        }
    };
    let spans = [
        ("threshold", span_of(&r.threshold)),
        ("atoms", span_of(&r.atoms).or(span_of(&r.pdb))),
    ];
    let threshold = value_or(&r.threshold, d.threshold);
    let field = cx.check(BlinnBlobs::new(atoms, threshold), &spans, &b.span())?;
    Ok((field, source))
}

/// A `[[soft]]` or `[[blob]]` table: the falloff K is the family, `d` its molecule defaults.
fn compact<K: Falloff>(
    cx: &Ctx,
    s: &Spanned<RawCompact>,
    d: &molecule::Defaults,
) -> Result<(CompactBlobs<K>, Option<MoleculeSource>), SceneError> {
    let r = s.get_ref();
    let keys = AtomKeys {
        table: s.span(),
        atoms: &r.atoms,
        pdb: &r.pdb,
        molecule: &r.molecule,
        per_atom: &r.strength,
        per_atom_key: "strength",
        colour: &r.colour,
    };
    let (atoms, source, default_threshold) = match atoms_from(cx, keys, d)? {
        AtomsFrom::List(list) => (
            atom_list(cx, list.get_ref(), |ar: &RawCompactAtom| {
                let atom = CompactAtom::new(
                    DVec3::from_array(*ar.centre.get_ref()),
                    *ar.radius.get_ref(),
                    *ar.strength.get_ref(),
                );
                let spans = [
                    ("centre", Some(ar.centre.span())),
                    ("radius", Some(ar.radius.span())),
                    ("strength", Some(ar.strength.span())),
                ];
                (atom, spans)
            })?,
            None,
            K::DEFAULT_THRESHOLD,
        ),
        AtomsFrom::Molecule(atoms, source) => {
            let strength = source.per_atom.unwrap_or(d.per_atom);
            let spans = [("strength", span_of(&r.strength))];
            let atoms = atoms
                .into_iter()
                .map(|(c, radius)| {
                    cx.check(CompactAtom::new(c, radius, strength), &spans, &s.span())
                })
                .collect::<Result<Vec<_>, _>>()?;
            (atoms, Some(source), d.threshold)
        }
    };
    let spans = [
        ("threshold", span_of(&r.threshold)),
        ("atoms", span_of(&r.atoms).or(span_of(&r.pdb))),
    ];
    let threshold = value_or(&r.threshold, default_threshold);
    let field = cx.check(CompactBlobs::new(atoms, threshold), &spans, &s.span())?;
    Ok((field, source))
}
