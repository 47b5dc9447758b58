//! `SceneError`: a scene-file problem located at `file:line:column`, with the field and what is
//! allowed.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Why a scene could not be loaded or saved.
#[derive(Debug)]
pub struct SceneError {
    /// The file (or a name such as `<memory>` for text given directly).
    pub file: PathBuf,
    /// 1-based line and column of the offending value, when known.
    pub location: Option<(usize, usize)>,
    /// What is wrong, starting with the field: `weight 1.5 is outside [-1, 1]`.
    pub message: String,
}

impl SceneError {
    /// An error at a byte span of `text`.
    pub fn at(
        file: &Path,
        text: &str,
        span: Option<Range<usize>>,
        message: impl Into<String>,
    ) -> Self {
        SceneError {
            file: file.to_path_buf(),
            location: span.map(|s| line_col(text, s.start)),
            message: message.into(),
        }
    }

    /// An error about the file as a whole (it cannot be read or written).
    pub fn file(file: &Path, message: impl Into<String>) -> Self {
        SceneError {
            file: file.to_path_buf(),
            location: None,
            message: message.into(),
        }
    }
}

/// The 1-based line and column (in characters) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Some((line, col)) => {
                write!(f, "{}:{line}:{col}: {}", self.file.display(), self.message)
            }
            None => write!(f, "{}: {}", self.file.display(), self.message),
        }
    }
}

impl std::error::Error for SceneError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_are_one_based() {
        let text = "a = 1\nbb = 2\n";
        assert_eq!(line_col(text, 0), (1, 1));
        assert_eq!(line_col(text, 11), (2, 6));
        let e = SceneError::at(Path::new("x.toml"), text, Some(11..12), "bb 2 is wrong");
        assert_eq!(e.to_string(), "x.toml:2:6: bb 2 is wrong");
    }
}
