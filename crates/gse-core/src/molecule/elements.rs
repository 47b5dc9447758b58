//! The chemical elements a molecule file may name, and the van der Waals radius of each that
//! the blob families size their atoms by.

/// Every element symbol, in the capitalisation files are normalised to.
const SYMBOLS: [&str; 118] = [
    "H", "He", "Li", "Be", "B", "C", "N", "O", "F", "Ne", "Na", "Mg", "Al", "Si", "P", "S", "Cl",
    "Ar", "K", "Ca", "Sc", "Ti", "V", "Cr", "Mn", "Fe", "Co", "Ni", "Cu", "Zn", "Ga", "Ge", "As",
    "Se", "Br", "Kr", "Rb", "Sr", "Y", "Zr", "Nb", "Mo", "Tc", "Ru", "Rh", "Pd", "Ag", "Cd", "In",
    "Sn", "Sb", "Te", "I", "Xe", "Cs", "Ba", "La", "Ce", "Pr", "Nd", "Pm", "Sm", "Eu", "Gd", "Tb",
    "Dy", "Ho", "Er", "Tm", "Yb", "Lu", "Hf", "Ta", "W", "Re", "Os", "Ir", "Pt", "Au", "Hg", "Tl",
    "Pb", "Bi", "Po", "At", "Rn", "Fr", "Ra", "Ac", "Th", "Pa", "U", "Np", "Pu", "Am", "Cm", "Bk",
    "Cf", "Es", "Fm", "Md", "No", "Lr", "Rf", "Db", "Sg", "Bh", "Hs", "Mt", "Ds", "Rg", "Cn", "Nh",
    "Fl", "Mc", "Lv", "Ts", "Og",
];

/// Bondi's van der Waals radii (J. Phys. Chem. 68, 441, 1964), in Å: every element he gives.
const BONDI: [(&str, f64); 38] = [
    ("H", 1.20),
    ("He", 1.40),
    ("Li", 1.82),
    ("C", 1.70),
    ("N", 1.55),
    ("O", 1.52),
    ("F", 1.47),
    ("Ne", 1.54),
    ("Na", 2.27),
    ("Mg", 1.73),
    ("Si", 2.10),
    ("P", 1.80),
    ("S", 1.80),
    ("Cl", 1.75),
    ("Ar", 1.88),
    ("K", 2.75),
    ("Ni", 1.63),
    ("Cu", 1.40),
    ("Zn", 1.39),
    ("Ga", 1.87),
    ("As", 1.85),
    ("Se", 1.90),
    ("Br", 1.85),
    ("Kr", 2.02),
    ("Pd", 1.63),
    ("Ag", 1.72),
    ("Cd", 1.58),
    ("In", 1.93),
    ("Sn", 2.17),
    ("Te", 2.06),
    ("I", 1.98),
    ("Xe", 2.16),
    ("Pt", 1.75),
    ("Au", 1.66),
    ("Hg", 1.55),
    ("Tl", 1.96),
    ("Pb", 2.02),
    ("U", 1.86),
];

/// The radius of an element Bondi does not give (iron, calcium, …), in Å: the size of his
/// largest common ones. Scenes may set any element's radius (`radii = { Fe = 1.9 }`).
pub const FALLBACK_RADIUS: f64 = 2.0;

/// A chemical element, by its symbol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Element(&'static str);

impl Element {
    /// The element a symbol names, in any capitalisation (`ZN`, `zn`, `Zn`); `None` for a
    /// symbol that is no element.
    pub fn from_symbol(symbol: &str) -> Option<Element> {
        let s = symbol.trim();
        SYMBOLS
            .iter()
            .find(|e| e.eq_ignore_ascii_case(s))
            .map(|e| Element(e))
    }

    /// Its symbol (`C`, `Zn`).
    pub fn symbol(self) -> &'static str {
        self.0
    }

    /// Hydrogen or deuterium (which files write as `D`).
    pub fn is_hydrogen(self) -> bool {
        self.0 == "H"
    }

    /// Bondi's van der Waals radius in Å, where he gives one.
    pub fn bondi_radius(self) -> Option<f64> {
        BONDI.iter().find(|(s, _)| *s == self.0).map(|(_, r)| *r)
    }

    /// Bondi's radius, or [`FALLBACK_RADIUS`].
    pub fn vdw_radius(self) -> f64 {
        self.bondi_radius().unwrap_or(FALLBACK_RADIUS)
    }
}

impl std::fmt::Display for Element {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symbols_are_read_in_any_case_and_radii_are_bondis() {
        assert_eq!(Element::from_symbol("ZN").unwrap().symbol(), "Zn");
        assert_eq!(Element::from_symbol(" c").unwrap().symbol(), "C");
        assert!(Element::from_symbol("Xx").is_none());
        assert!(Element::from_symbol("").is_none());
        for (s, r) in [
            ("C", 1.70),
            ("N", 1.55),
            ("O", 1.52),
            ("S", 1.80),
            ("P", 1.80),
            ("H", 1.20),
        ] {
            assert_eq!(Element::from_symbol(s).unwrap().vdw_radius(), r);
        }
        assert_eq!(
            Element::from_symbol("Fe").unwrap().vdw_radius(),
            FALLBACK_RADIUS
        );
        // Every Bondi entry is an element.
        assert!(BONDI.iter().all(|(s, _)| Element::from_symbol(s).is_some()));
    }
}
