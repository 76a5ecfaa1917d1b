//! Atomic writes and report folders.

use crate::{html, Csv, Plot, ReportError, Summary};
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

/// A report folder: files written atomically into it, the figures, tables and summary collected
/// for its `index.html`.
#[derive(Debug)]
pub struct ReportDir {
    dir: PathBuf,
    figures: Vec<(PathBuf, String)>,
    tables: Vec<PathBuf>,
    summary: Option<(PathBuf, Summary)>,
    links: Vec<(PathBuf, String)>,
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
            links: Vec::new(),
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

    /// Write the summary as `summary.md`; the index shows it (its tables as HTML tables, its
    /// findings as a table of verdicts) and links the file.
    pub fn summary(&mut self, summary: impl Into<Summary>) -> Result<PathBuf, ReportError> {
        let summary = summary.into();
        let p = self.dir.join("summary.md");
        write_atomic(&p, summary.to_markdown().as_bytes())?;
        self.summary = Some((p.clone(), summary));
        Ok(p)
    }

    /// Link a file or sub-report already written under the folder from the index, with a label.
    pub fn link(&mut self, path: &Path, label: impl Into<String>) {
        self.links.push((path.to_path_buf(), label.into()));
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
        let text = html::Index {
            dir: &self.dir,
            title,
            intro,
            summary: self.summary.as_ref().map(|(_, s)| s),
            summary_file: self.summary.as_ref().map(|(p, _)| p.as_path()),
            figures: &self.figures,
            tables: &self.tables,
            links: &self.links,
        }
        .render();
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
