//! The editing state: the scene, the object being edited, the selected gravity point, undo
//! history and whether there are unsaved changes. Every edit goes through the model types' own
//! constructors, so the viewer validates values exactly as scene files do.
//!
//! A GSE model is edited point by point; an atom object (Blinn, soft, blob — a molecule or a
//! list of atoms) by its family's global parameters: threshold, every atom's blobbiness or
//! strength and, for a molecule, its colouring. Edits go through `Editor::edit_object`, which
//! takes any change of one object, so per-atom edits can join it later.

use crate::history::History;
use glam::DVec3;
use gse_core::scene::{Light, Material, Object, Scene, SceneError};
use gse_core::{AnyField, BumpFn, GravityPoint, GseModel, ModelError, ShapeFn};
use std::path::{Path, PathBuf};

/// The editor's state. See the module docs.
pub struct Editor {
    scene: Scene,
    path: Option<PathBuf>,
    dirty: bool,
    history: History,
    /// The object being edited (an index into the scene's objects).
    object: usize,
    /// The selected gravity point of the edited model.
    pub selected: Option<usize>,
    /// The last refused edit, shown to the user.
    pub error: Option<String>,
    /// Counts changes to the scene, so views know when to redraw.
    generation: u64,
}

impl Editor {
    /// Edits `scene`, loaded from `path` if it came from a file.
    pub fn new(scene: Scene, path: Option<PathBuf>) -> Editor {
        // The first GSE model if there is one (the points are what there is most to edit).
        let object = scene
            .objects
            .iter()
            .position(|o| matches!(o.field, AnyField::Gse(_)))
            .unwrap_or(0);
        Editor {
            scene,
            path,
            dirty: false,
            history: History::default(),
            object,
            selected: None,
            error: None,
            generation: 0,
        }
    }

    /// The scene as edited.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The file the scene is saved to.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Whether there are unsaved changes.
    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// Increases with every change.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The index of the object being edited.
    pub fn object_index(&self) -> usize {
        self.object
    }

    /// The object being edited.
    pub fn object(&self) -> &Object {
        &self.scene.objects[self.object]
    }

    /// Edits object `i` from now on (not an edit: nothing to undo). Out of range is ignored.
    pub fn select_object(&mut self, i: usize) {
        if i < self.scene.objects.len() && i != self.object {
            self.object = i;
            self.selected = None;
        }
    }

    /// The edited object's GSE model, if it is one.
    pub fn model(&self) -> Option<&GseModel> {
        match &self.object().field {
            AnyField::Gse(m) => Some(m),
            _ => None,
        }
    }

    /// Whether undo / redo have anything to do.
    pub fn can_undo(&self) -> bool {
        self.history.can_undo()
    }

    /// See [`Editor::can_undo`].
    pub fn can_redo(&self) -> bool {
        self.history.can_redo()
    }

    fn changed(&mut self) {
        self.dirty = true;
        self.generation += 1;
        self.error = None;
    }

    /// Replaces the edited object with `f(object)` if that is valid; records an undo step when
    /// `record` (a drag records once, at its start). Returns whether the edit was taken; a
    /// refused one leaves its message in [`Editor::error`].
    fn edit_object(
        &mut self,
        record: bool,
        f: impl FnOnce(&Object) -> Result<Object, ModelError>,
    ) -> bool {
        match f(self.object()) {
            Ok(new) => {
                if record {
                    self.history.record(self.scene.clone());
                }
                self.scene.objects[self.object] = new;
                self.changed();
                true
            }
            Err(e) => {
                self.error = Some(e.to_string());
                false
            }
        }
    }

    /// [`Editor::edit_object`] for a GSE model: refused when the object is not one.
    fn edit_model(
        &mut self,
        record: bool,
        f: impl FnOnce(&GseModel) -> Result<GseModel, ModelError>,
    ) -> bool {
        self.edit_object(record, |o| match &o.field {
            AnyField::Gse(m) => Ok(Object {
                field: AnyField::Gse(f(m)?),
                ..o.clone()
            }),
            other => Err(ModelError::new(
                "points",
                format!(
                    "a [[{}]] object has atoms, not gravity points",
                    other.kind()
                ),
            )),
        })
    }

    /// Sets an atom object's threshold.
    pub fn set_threshold(&mut self, threshold: f64, record: bool) -> bool {
        self.edit_object(record, |o| {
            Ok(Object {
                field: o.field.with_threshold(threshold)?,
                ..o.clone()
            })
        })
    }

    /// Gives every atom of an atom object blobbiness (Blinn) or strength (soft, blob) `v`.
    pub fn set_atom_parameter(&mut self, v: f64, record: bool) -> bool {
        self.edit_object(record, |o| {
            let mut source = o.source.clone();
            if let Some(s) = &mut source {
                s.per_atom = Some(v);
            }
            Ok(Object {
                field: o.field.with_atom_parameter(v)?,
                source,
                ..o.clone()
            })
        })
    }

    /// Colours a molecule by its atoms' elements, or plainly by its material.
    pub fn set_colour_by_element(&mut self, by_element: bool) -> bool {
        self.edit_object(true, |o| {
            let mut source = o.source.clone().ok_or_else(|| {
                ModelError::new(
                    "colour",
                    "colouring by element needs a molecule (pdb = …)".to_string(),
                )
            })?;
            source.by_element = by_element;
            Ok(Object {
                source: Some(source),
                ..o.clone()
            })
        })
    }

    fn rebuild(m: &GseModel, points: Vec<GravityPoint>) -> Result<GseModel, ModelError> {
        GseModel::new(points, m.size(), m.shape(), m.bump())
    }

    /// Records an undo step for a drag that is starting.
    pub fn begin_drag(&mut self) {
        self.history.record(self.scene.clone());
    }

    /// Moves point `i`; `record` adds an undo step (false while dragging).
    pub fn move_point(&mut self, i: usize, position: DVec3, record: bool) -> bool {
        self.edit_model(record, |m| {
            let mut pts = m.points().to_vec();
            let p = pts
                .get(i)
                .ok_or_else(|| ModelError::new("points", format!("has no point {i}")))?;
            pts[i] = GravityPoint::new(position, p.weight())?;
            Self::rebuild(m, pts)
        })
    }

    /// Sets the weight of point `i`.
    pub fn set_weight(&mut self, i: usize, weight: f64, record: bool) -> bool {
        self.edit_model(record, |m| {
            let mut pts = m.points().to_vec();
            let p = pts
                .get(i)
                .ok_or_else(|| ModelError::new("points", format!("has no point {i}")))?;
            pts[i] = GravityPoint::new(p.position(), weight)?;
            Self::rebuild(m, pts)
        })
    }

    /// Adds a point of weight 1 beside the model's centroid and selects it.
    pub fn add_point(&mut self) -> bool {
        self.push_point(|m| {
            let n = m.points().len() as f64;
            let c = m.points().iter().fold(DVec3::ZERO, |s, p| s + p.position()) / n;
            GravityPoint::new(c + DVec3::new(m.size() * 0.5, m.size() * 0.25, 0.0), 1.0)
        })
    }

    /// Duplicates point `i`, a little to the side (coincident points are not allowed), and
    /// selects the copy.
    pub fn duplicate(&mut self, i: usize) -> bool {
        self.push_point(|m| {
            let p = *m
                .points()
                .get(i)
                .ok_or_else(|| ModelError::new("points", format!("has no point {i}")))?;
            GravityPoint::new(
                p.position() + DVec3::new(m.size() * 0.3, 0.0, 0.0),
                p.weight(),
            )
        })
    }

    /// Appends the point `make` gives for the current model (an undoable edit) and selects it.
    fn push_point(
        &mut self,
        make: impl FnOnce(&GseModel) -> Result<GravityPoint, ModelError>,
    ) -> bool {
        let ok = self.edit_model(true, |m| {
            let mut pts = m.points().to_vec();
            pts.push(make(m)?);
            Self::rebuild(m, pts)
        });
        if ok {
            self.selected = self.model().map(|m| m.points().len() - 1);
        }
        ok
    }

    /// Deletes point `i` (not the last one).
    pub fn delete(&mut self, i: usize) -> bool {
        let ok = self.edit_model(true, |m| {
            let mut pts = m.points().to_vec();
            if i >= pts.len() {
                return Err(ModelError::new("points", format!("has no point {i}")));
            }
            pts.remove(i);
            Self::rebuild(m, pts)
        });
        if ok {
            self.selected = None;
        }
        ok
    }

    /// Sets the size d.
    pub fn set_size(&mut self, size: f64, record: bool) -> bool {
        self.edit_model(record, |m| {
            GseModel::new(m.points().to_vec(), size, m.shape(), m.bump())
        })
    }

    /// Sets the shape function.
    pub fn set_shape(&mut self, shape: ShapeFn, record: bool) -> bool {
        self.edit_model(record, |m| {
            GseModel::new(m.points().to_vec(), m.size(), shape, m.bump())
        })
    }

    /// Sets the bump function.
    pub fn set_bump(&mut self, bump: BumpFn, record: bool) -> bool {
        self.edit_model(record, |m| {
            GseModel::new(m.points().to_vec(), m.size(), m.shape(), bump)
        })
    }

    /// Replaces the first light (or adds one).
    pub fn set_light(&mut self, light: Light, record: bool) {
        if record {
            self.history.record(self.scene.clone());
        }
        match self.scene.lights.first_mut() {
            Some(l) => *l = light,
            None => self.scene.lights.push(light),
        }
        self.changed();
    }

    /// Replaces the edited object's material (adding it to the scene if it had the default).
    pub fn set_material(&mut self, material: Material, record: bool) {
        let i = self.object;
        if record {
            self.history.record(self.scene.clone());
        }
        let idx = self.scene.objects[i].material;
        if idx == 0 {
            self.scene.materials.push(material);
            self.scene.objects[i].material = self.scene.materials.len() - 1;
        } else {
            self.scene.materials[idx] = material;
        }
        self.changed();
    }

    /// Reports a refused value from a field the model types did not see (a light, a material).
    pub fn refuse(&mut self, e: ModelError) {
        self.error = Some(e.to_string());
    }

    /// Undoes the last edit.
    pub fn undo(&mut self) {
        if let Some(s) = self.history.undo(self.scene.clone()) {
            self.scene = s;
            self.clamp_selection();
            self.changed();
        }
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) {
        if let Some(s) = self.history.redo(self.scene.clone()) {
            self.scene = s;
            self.clamp_selection();
            self.changed();
        }
    }

    fn clamp_selection(&mut self) {
        let n = self.model().map_or(0, |m| m.points().len());
        if self.selected.is_some_and(|s| s >= n) {
            self.selected = None;
        }
    }

    /// Opens a scene file, replacing the current scene (the caller confirms unsaved changes).
    pub fn open(&mut self, path: &Path) -> Result<(), SceneError> {
        let scene = Scene::load(path)?;
        let generation = self.generation + 1;
        *self = Editor::new(scene, Some(path.to_path_buf()));
        self.generation = generation;
        Ok(())
    }

    /// Saves to `path` atomically and remembers it.
    pub fn save(&mut self, path: &Path) -> Result<(), SceneError> {
        self.scene.save(path)?;
        self.path = Some(path.to_path_buf());
        self.dirty = false;
        Ok(())
    }

    /// The window title: the file name, with `*` for unsaved changes.
    pub fn title(&self) -> String {
        let name = self
            .path
            .as_ref()
            .and_then(|p| p.file_name())
            .map_or("untitled".into(), |n| n.to_string_lossy().into_owned());
        format!("GSE — {name}{}", if self.dirty { " *" } else { "" })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn duplicating_a_point_adds_a_selected_copy_beside_it_and_undo_removes_it() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let mut ed = Editor::new(scene, None);
        let before = ed.model().unwrap().points().to_vec();
        assert!(ed.duplicate(3));
        let pts = ed.model().unwrap().points();
        assert_eq!(pts.len(), before.len() + 1);
        let copy = pts[before.len()];
        assert_eq!(copy.weight(), before[3].weight());
        assert!((copy.position() - before[3].position()).length() > 0.0);
        assert_eq!(ed.selected, Some(before.len()));
        assert!(!ed.duplicate(99), "no point 99");
        assert_eq!(ed.model().unwrap().points().len(), before.len() + 1);
        ed.undo();
        assert_eq!(ed.model().unwrap().points(), &before[..]);
    }

    #[test]
    fn family_parameters_are_validated_and_refused_where_they_do_not_belong() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        let load = |name: &str| Scene::load(&dir.join(name)).unwrap_or_else(|e| panic!("{e}"));
        // A GSE model has no threshold, no atoms and no colouring by element.
        let mut ed = Editor::new(load("default.toml"), None);
        assert!(!ed.set_threshold(0.5, true));
        assert!(ed.error.as_deref().unwrap().contains("threshold"));
        assert!(!ed.set_atom_parameter(1.0, true));
        assert!(!ed.set_colour_by_element(false));
        assert!(!ed.can_undo() && !ed.is_dirty());
        // Blinn's blobbiness must stay negative; the refusal leaves the model as it was.
        let mut ed = Editor::new(load("blinn-molecule.toml"), None);
        let before = ed.object().clone();
        assert!(!ed.set_atom_parameter(0.5, true));
        assert!(ed.error.as_deref().unwrap().contains("blobbiness"));
        assert_eq!(ed.object(), &before);
        assert!(ed.set_atom_parameter(-3.0, true));
        assert_eq!(
            ed.object().field.shared_atom_parameter(),
            Some(("blobbiness", -3.0))
        );
        assert!(!ed.set_threshold(0.0, true), "a threshold must be > 0");
        assert!(ed.set_threshold(0.8, true));
        assert_eq!(ed.object().field.threshold(), Some(0.8));
        ed.undo();
        ed.undo();
        assert_eq!(ed.object(), &before);
    }
}
