//! The side panel: which object is edited, its own controls — a GSE model's gravity points,
//! size, shape and bump, or an atom object's atoms and global parameters — then the first light
//! and the object's material. Controls only report an [`Action`]; it is applied after the panel
//! is drawn, through the [`Editor`](crate::editor::Editor)'s validated edits.

use super::GseApp;
use eframe::egui::{self, Color32};
use glam::DVec3;
use gse_core::scene::{Light, LightKind, Material};
use gse_core::{AnyField, BumpFn, GseModel, Ripple, ShapeFamily, ShapeFn};

impl GseApp {
    pub(super) fn side_panel(&mut self, ui: &mut egui::Ui) {
        egui::ScrollArea::vertical().show(ui, |ui| {
            self.object_chooser(ui);
            let action = match self.editor.model().cloned() {
                Some(model) => self.gse_controls(ui, &model),
                None => self.atom_controls(ui),
            };
            ui.separator();
            self.light_and_material(ui);
            if let Some(e) = &self.editor.error {
                ui.colored_label(Color32::from_rgb(220, 80, 60), e);
            }
            if let Some(a) = action {
                self.apply(a);
            }
        });
    }

    /// Which object the panel edits, when the scene has more than one.
    fn object_chooser(&mut self, ui: &mut egui::Ui) {
        let objects = &self.editor.scene().objects;
        if objects.len() < 2 {
            return;
        }
        let label = |i: usize| {
            let o = &objects[i];
            match (&o.name, &o.source) {
                (Some(n), _) => format!("{n} ({})", o.field.kind()),
                (None, Some(m)) => format!("#{i} {} ({})", m.pdb, o.field.kind()),
                (None, None) => format!("#{i} ({})", o.field.kind()),
            }
        };
        let current = self.editor.object_index();
        let mut chosen = current;
        egui::ComboBox::from_label("object")
            .selected_text(label(current))
            .show_ui(ui, |ui| {
                for i in 0..objects.len() {
                    ui.selectable_value(&mut chosen, i, label(i));
                }
            });
        if chosen != current {
            self.editor.select_object(chosen);
        }
        ui.separator();
    }

    /// A GSE model's gravity points, size, shape and bump.
    fn gse_controls(&mut self, ui: &mut egui::Ui, model: &GseModel) -> Option<Action> {
        let mut action = None;
        ui.heading("Gravity points");
        for (i, p) in model.points().iter().enumerate() {
            let selected = self.editor.selected == Some(i);
            ui.horizontal(|ui| {
                if ui.selectable_label(selected, format!("#{i}")).clicked() {
                    self.editor.selected = Some(i);
                }
                let mut pos = p.position().to_array();
                let mut changed = false;
                let mut started = false;
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    let r = ui.add(
                        egui::DragValue::new(&mut pos[k])
                            .speed(0.01)
                            .prefix(format!("{axis} ")),
                    );
                    changed |= r.changed();
                    started |= r.drag_started() || (r.changed() && !r.dragged());
                }
                if changed {
                    action = Some(Action::Move(i, DVec3::from_array(pos), started));
                }
            });
            let mut w = p.weight();
            let r =
                ui.add(egui::Slider::new(&mut w, -1.0..=1.0).text(format!("weight of point {i}")));
            if r.changed() {
                action = Some(Action::Weight(i, w, r.drag_started() || !r.dragged()));
            }
        }
        ui.horizontal(|ui| {
            if ui.button("Add point").clicked() {
                action = Some(Action::Add);
            }
            if let Some(s) = self.editor.selected {
                if ui.button("Duplicate").clicked() {
                    action = Some(Action::Duplicate(s));
                }
                if ui.button("Delete").clicked() {
                    action = Some(Action::Delete(s));
                }
            }
        });
        ui.separator();
        ui.heading("Model");
        let mut d = model.size();
        let r = ui.add(
            egui::DragValue::new(&mut d)
                .speed(0.005)
                .range(0.001..=100.0)
                .prefix("size d "),
        );
        if r.changed() {
            action = Some(Action::Size(d, r.drag_started() || !r.dragged()));
        }
        let shape = model.shape();
        ui.horizontal(|ui| {
            ui.label("shape");
            for f in ShapeFamily::ALL {
                if ui.radio(shape.family() == f, f.name()).clicked() && shape.family() != f {
                    action = Some(Action::Shape(ShapeFn::default_for(f), true));
                }
            }
        });
        if let (Some(name), Some(mut p)) = (shape.family().parameter(), shape.param()) {
            let r = ui.add(
                egui::DragValue::new(&mut p)
                    .speed(0.02)
                    .prefix(format!("{name} ")),
            );
            if r.changed() {
                match ShapeFn::new(shape.family(), p) {
                    Ok(s) => action = Some(Action::Shape(s, r.drag_started() || !r.dragged())),
                    Err(e) => self.editor.refuse(e),
                }
            }
        }
        let bump = model.bump();
        ui.horizontal(|ui| {
            ui.label("bump");
            if ui.radio(bump == BumpFn::None, "none").clicked() && bump != BumpFn::None {
                action = Some(Action::Bump(BumpFn::None, true));
            }
            if ui
                .radio(matches!(bump, BumpFn::Ripple(_)), "ripple")
                .clicked()
                && bump == BumpFn::None
            {
                action = Some(Action::Bump(
                    BumpFn::Ripple(Ripple::new(0.05, 0.25, 0.0).expect("valid")),
                    true,
                ));
            }
        });
        if let BumpFn::Ripple(r) = bump {
            let (mut a, mut l, mut t) = (r.amplitude(), r.wavelength(), r.phase());
            let ra = ui.add(
                egui::DragValue::new(&mut a)
                    .speed(0.002)
                    .prefix("amplitude "),
            );
            let rl = ui.add(
                egui::DragValue::new(&mut l)
                    .speed(0.002)
                    .prefix("wavelength "),
            );
            let rt = ui.add(egui::DragValue::new(&mut t).speed(0.02).prefix("phase "));
            if ra.changed() || rl.changed() || rt.changed() {
                let start = [&ra, &rl, &rt]
                    .iter()
                    .any(|r| r.drag_started() || (r.changed() && !r.dragged()));
                match Ripple::new(a, l, t) {
                    Ok(r) => action = Some(Action::Bump(BumpFn::Ripple(r), start)),
                    Err(e) => self.editor.refuse(e),
                }
            }
        }
        action
    }

    /// An atom object: its atoms (by element for a molecule), its threshold, every atom's
    /// blobbiness or strength, and a molecule's colouring.
    fn atom_controls(&mut self, ui: &mut egui::Ui) -> Option<Action> {
        let mut action = None;
        let object = self.editor.object().clone();
        let field = &object.field;
        ui.heading(match field {
            AnyField::Blinn(_) => "Blinn molecule",
            AnyField::Soft(_) => "Soft objects",
            _ => "POV-Ray blob",
        });
        match &object.source {
            Some(m) => {
                ui.label(format!("{} — {} atoms", m.pdb, field.len()));
                let counts: Vec<String> =
                    m.counts.iter().map(|(e, n)| format!("{e} {n}")).collect();
                ui.label(counts.join(" · "));
            }
            None => {
                ui.label(format!("{} atoms", field.len()));
            }
        }
        if let Some(mut t) = field.threshold() {
            let r = labelled_value(ui, "threshold", &mut t, 0.005, 1e-3..=1e3);
            if r.changed() {
                action = Some(Action::Threshold(t, r.drag_started() || !r.dragged()));
            }
        }
        if let Some((name, mut v)) = field.shared_atom_parameter() {
            // Blinn's blobbiness must stay < 0; a strength may be either sign.
            let range = match field {
                AnyField::Blinn(_) => -1e3..=-1e-3,
                _ => -1e3..=1e3,
            };
            let r = labelled_value(ui, &format!("{name} of every atom"), &mut v, 0.01, range);
            if r.changed() {
                action = Some(Action::AtomParameter(v, r.drag_started() || !r.dragged()));
            }
        }
        if let Some(m) = &object.source {
            ui.horizontal(|ui| {
                ui.label("colour");
                if ui.radio(m.by_element, "by element").clicked() && !m.by_element {
                    action = Some(Action::ColourByElement(true));
                }
                if ui.radio(!m.by_element, "material").clicked() && m.by_element {
                    action = Some(Action::ColourByElement(false));
                }
            });
        }
        action
    }

    fn light_and_material(&mut self, ui: &mut egui::Ui) {
        ui.heading("Light");
        if let Some(light) = self.editor.scene().lights.first().copied() {
            let (mut v, is_point) = match light.kind() {
                LightKind::Point(p) => (p.to_array(), true),
                LightKind::Directional(d) => (d.to_array(), false),
            };
            let mut intensity = light.intensity();
            let mut changed = false;
            let mut start = false;
            ui.horizontal(|ui| {
                ui.label(if is_point { "position" } else { "direction" });
                for (c, axis) in v.iter_mut().zip(["x ", "y ", "z "]) {
                    let r = ui.add(egui::DragValue::new(c).speed(0.05).prefix(axis));
                    changed |= r.changed();
                    start |= r.drag_started() || (r.changed() && !r.dragged());
                }
            });
            let r = ui.add(egui::Slider::new(&mut intensity, 0.0..=3.0).text("intensity"));
            changed |= r.changed();
            start |= r.drag_started() || (r.changed() && !r.dragged());
            if changed {
                let kind = if is_point {
                    LightKind::Point(DVec3::from_array(v))
                } else {
                    LightKind::Directional(DVec3::from_array(v))
                };
                match Light::new(kind, light.colour(), intensity) {
                    Ok(l) => self.editor.set_light(l, start),
                    Err(e) => self.editor.refuse(e),
                }
            }
        }
        ui.heading("Material");
        let i = self.editor.object_index();
        let m = self
            .editor
            .scene()
            .material_of(&self.editor.scene().objects[i])
            .clone();
        let mut colour = m.colour().map(|c| c as f32);
        let (mut diffuse, mut specular, mut shininess) = (m.diffuse(), m.specular(), m.shininess());
        let mut changed = false;
        let mut start = false;
        ui.horizontal(|ui| {
            ui.label("colour");
            let r = ui.color_edit_button_rgb(&mut colour);
            changed |= r.changed();
            start |= r.changed();
        });
        for (v, name, range) in [
            (&mut diffuse, "diffuse", 0.0..=1.0),
            (&mut specular, "specular", 0.0..=1.0),
            (&mut shininess, "shininess", 1.0..=512.0),
        ] {
            let r = ui.add(egui::Slider::new(v, range).text(name));
            changed |= r.changed();
            start |= r.drag_started() || (r.changed() && !r.dragged());
        }
        if changed {
            let name = if m.name() == "default" {
                "edited".to_string()
            } else {
                m.name().to_string()
            };
            match Material::new(
                name,
                colour.map(f64::from),
                m.ambient(),
                diffuse,
                specular,
                shininess,
            ) {
                Ok(m) => self.editor.set_material(m, start),
                Err(e) => self.editor.refuse(e),
            }
        }
    }

    fn apply(&mut self, a: Action) {
        match a {
            Action::Move(i, p, record) => {
                self.editor.move_point(i, p, record);
            }
            Action::Weight(i, w, record) => {
                self.editor.set_weight(i, w, record);
            }
            Action::Add => {
                self.editor.add_point();
            }
            Action::Duplicate(i) => {
                self.editor.duplicate(i);
            }
            Action::Delete(i) => {
                self.editor.delete(i);
            }
            Action::Size(d, record) => {
                self.editor.set_size(d, record);
            }
            Action::Shape(s, record) => {
                self.editor.set_shape(s, record);
            }
            Action::Bump(b, record) => {
                self.editor.set_bump(b, record);
            }
            Action::Threshold(t, record) => {
                self.editor.set_threshold(t, record);
            }
            Action::AtomParameter(v, record) => {
                self.editor.set_atom_parameter(v, record);
            }
            Action::ColourByElement(on) => {
                self.editor.set_colour_by_element(on);
            }
        }
    }
}

/// An edit from the side panel, applied after the panel is drawn.
pub(super) enum Action {
    Move(usize, DVec3, bool),
    Weight(usize, f64, bool),
    Add,
    Duplicate(usize),
    Delete(usize),
    Size(f64, bool),
    Shape(ShapeFn, bool),
    Bump(BumpFn, bool),
    Threshold(f64, bool),
    AtomParameter(f64, bool),
    ColourByElement(bool),
}

/// A number dragged or typed, with a label that names it (to the user and to accessibility).
fn labelled_value(
    ui: &mut egui::Ui,
    name: &str,
    value: &mut f64,
    speed: f64,
    range: std::ops::RangeInclusive<f64>,
) -> egui::Response {
    ui.horizontal(|ui| {
        let label = ui.label(name);
        ui.add(egui::DragValue::new(value).speed(speed).range(range))
            .labelled_by(label.id)
    })
    .inner
}
