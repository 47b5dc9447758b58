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

/// Jmol's CPK colours (sRGB, 0–255) of the elements proteins, nucleic acids and their ligands
/// are mostly made of; every other element takes [`OTHER_CPK`].
const CPK: [(&str, [u8; 3]); 20] = [
    ("H", [255, 255, 255]),
    ("C", [144, 144, 144]),
    ("N", [48, 80, 248]),
    ("O", [255, 13, 13]),
    ("F", [144, 224, 80]),
    ("Na", [171, 92, 242]),
    ("Mg", [138, 255, 0]),
    ("P", [255, 128, 0]),
    ("S", [255, 255, 48]),
    ("Cl", [31, 240, 31]),
    ("K", [143, 64, 212]),
    ("Ca", [61, 255, 0]),
    ("Mn", [156, 122, 199]),
    ("Fe", [224, 102, 51]),
    ("Co", [240, 144, 160]),
    ("Ni", [80, 208, 80]),
    ("Cu", [200, 128, 51]),
    ("Zn", [125, 128, 176]),
    ("Se", [255, 161, 0]),
    ("Br", [166, 41, 41]),
];

/// The colour of an element [`CPK`] does not list: Jmol's pink for the unusual.
const OTHER_CPK: [u8; 3] = [255, 20, 147];

/// The radius of an element Bondi does not give (iron, calcium, …), in Å: the size of his
/// largest common ones. Scenes may set any element's radius (`radii = { Fe = 1.9 }`).
pub const FALLBACK_RADIUS: f64 = 2.0;

/// A chemical element, by its symbol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Element(&'static str);

impl Element {
    /// The element a symbol names, in any capitalisation (`ZN`, `zn`, `Zn`), deuterium's `D`
    /// as hydrogen; `None` for a symbol that is no element.
    pub fn from_symbol(symbol: &str) -> Option<Element> {
        let s = symbol.trim();
        if s.eq_ignore_ascii_case("D") {
            return Some(Element("H"));
        }
        SYMBOLS
            .iter()
            .find(|e| e.eq_ignore_ascii_case(s))
            .map(|e| Element(e))
    }

    /// Its symbol (`C`, `Zn`).
    pub fn symbol(self) -> &'static str {
        self.0
    }

    /// Hydrogen (deuterium included: [`Element::from_symbol`] reads `D` as hydrogen).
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

    /// Its CPK colour (Jmol's palette), in linear RGB as materials take colours: carbon grey,
    /// nitrogen blue, oxygen red, sulfur yellow, …; pink for an element the palette leaves out.
    pub fn cpk_colour(self) -> [f64; 3] {
        let srgb = CPK
            .iter()
            .find(|(s, _)| *s == self.0)
            .map_or(OTHER_CPK, |(_, c)| *c);
        srgb.map(|c| {
            let s = f64::from(c) / 255.0;
            if s <= 0.04045 {
                s / 12.92
            } else {
                ((s + 0.055) / 1.055).powf(2.4)
            }
        })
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
        assert!(
            Element::from_symbol("D").unwrap().is_hydrogen(),
            "deuterium"
        );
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
        // Every Bondi and CPK entry is an element.
        assert!(BONDI.iter().all(|(s, _)| Element::from_symbol(s).is_some()));
        assert!(CPK.iter().all(|(s, _)| Element::from_symbol(s).is_some()));
        // Linear light: sRGB 144 is 0.279; white stays 1.
        let c = Element::from_symbol("C").unwrap().cpk_colour();
        assert!((c[0] - 0.2789).abs() < 1e-3, "{c:?}");
        assert_eq!(Element::from_symbol("H").unwrap().cpk_colour(), [1.0; 3]);
    }
}
