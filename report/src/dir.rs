//! Atomic writes and report folders.

use crate::{html, Csv, Plot, ReportError};
use std::path::{Path, PathBuf};

/// Write `contents` to `path` atomically: into a temporary file beside it, then rename (the
/// folder is created if needed).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), ReportError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| ReportError::io(dir, e))?;
    }
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, contents).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        ReportError::io(path, e)
    })?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        ReportError::io(path, e)
    })
}

/// A report folder: files written atomically into it, the figures and tables collected for
/// its `index.html`.
#[derive(Debug)]
pub struct ReportDir {
    dir: PathBuf,
    figures: Vec<(PathBuf, String)>,
    tables: Vec<PathBuf>,
    summary: Option<String>,
}

impl ReportDir {
    /// Create (or reuse) the folder.
    pub fn create(dir: &Path) -> Result<Self, ReportError> {
        std::fs::create_dir_all(dir).map_err(|e| ReportError::io(dir, e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            figures: Vec::new(),
            tables: Vec::new(),
            summary: None,
        })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Write a CSV table (listed in the index).
    pub fn csv(&mut self, name: &str, csv: &Csv) -> Result<PathBuf, ReportError> {
        let p = self.dir.join(name);
        write_atomic(&p, csv.render().as_bytes())?;
        self.tables.push(p.clone());
        Ok(p)
    }

    /// Draw a plot to an SVG file (shown in the index with its caption).
    pub fn figure(
        &mut self,
        name: &str,
        plot: &Plot,
        caption: impl Into<String>,
    ) -> Result<PathBuf, ReportError> {
        let p = self.dir.join(name);
        write_atomic(&p, plot.to_svg()?.as_bytes())?;
        self.figures.push((p.clone(), caption.into()));
        Ok(p)
    }

    /// Write an SVG figure drawn by hand (shown in the index with its caption).
    pub fn svg(
        &mut self,
        name: &str,
        svg: &str,
        caption: impl Into<String>,
    ) -> Result<PathBuf, ReportError> {
        let p = self.dir.join(name);
        write_atomic(&p, svg.as_bytes())?;
        self.figures.push((p.clone(), caption.into()));
        Ok(p)
    }

    /// Write the markdown summary (`summary.md`, linked from the index).
    pub fn summary(&mut self, text: &str) -> Result<PathBuf, ReportError> {
        let p = self.dir.join("summary.md");
        write_atomic(&p, text.as_bytes())?;
        self.summary = Some("summary.md".into());
        Ok(p)
    }

    /// Write any other file (not listed).
    pub fn file(&self, name: &str, contents: &[u8]) -> Result<PathBuf, ReportError> {
        let p = self.dir.join(name);
        write_atomic(&p, contents)?;
        Ok(p)
    }

    /// Write `index.html` with the figures and tables written so far.
    pub fn index(&self, title: &str, intro: &str) -> Result<PathBuf, ReportError> {
        let p = self.dir.join("index.html");
        let text = html::index_html(
            title,
            intro,
            &self.figures,
            &self.tables,
            self.summary.as_deref(),
        );
        write_atomic(&p, text.as_bytes())?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An atomic write leaves no temporary file behind, and a write into a folder that cannot be
    /// created fails with the path named (and no file).
    #[test]
    fn atomic_writes_leave_no_temporary_files() {
        let d = std::env::temp_dir().join(format!("railcurve-report-{}", std::process::id()));
        let p = d.join("a.csv");
        write_atomic(&p, b"x\n").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "x\n");
        assert!(!d.join("a.csv.tmp").exists());
        let blocked = p.join("b.csv"); // a.csv is a file, not a folder
        let e = write_atomic(&blocked, b"y").unwrap_err().to_string();
        assert!(e.contains("a.csv"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
