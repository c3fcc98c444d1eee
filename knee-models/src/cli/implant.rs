//! `knee implant build|list`: representative designs from their descriptions.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use knee_models::geometry::GeometryFile;
use knee_models::geometry::design::Description;
use knee_models::params::data_dir;
use knee_models::params::write::replace_file;

use super::CliError;

/// The implant subcommands.
#[derive(Debug, Subcommand)]
pub enum ImplantCommand {
    /// Build a design's geometry file from its description (data/implants/designs/*.toml).
    Build(BuildArgs),
    /// The shipped designs: file, label, name and where the numbers come from.
    List,
}

/// `knee implant build`.
#[derive(Debug, Args)]
pub struct BuildArgs {
    /// The design description.
    description: PathBuf,
    /// The geometry file to write (default: data/implants/<description's name>.toml,
    /// where `--implant <name>` finds it).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// Runs an implant subcommand.
pub fn run(cmd: ImplantCommand) -> Result<(), CliError> {
    match cmd {
        ImplantCommand::Build(a) => build(a),
        ImplantCommand::List => list(),
    }
}

fn library() -> PathBuf {
    data_dir().join("implants")
}

fn build(a: BuildArgs) -> Result<(), CliError> {
    let description = Description::load(&a.description)?;
    let name = a
        .description
        .file_name()
        .ok_or_else(|| CliError(format!("{}: not a file", a.description.display())))?;
    let output = a.output.unwrap_or_else(|| library().join(name));
    let text = description.geometry_text(&shown(&a.description));
    // The file must load as every geometry file does before it replaces anything.
    GeometryFile::parse(&text, &output.display().to_string())?;
    replace_file(&output, &text).map_err(|e| CliError(format!("{}: {e}", output.display())))?;
    say!("wrote {}", output.display());
    Ok(())
}

/// The description as the generated file names it: relative to the library for a
/// shipped one (`designs/medial_pivot.toml`), so the name holds on any checkout.
fn shown(path: &Path) -> String {
    let relative = match (path.canonicalize(), library().canonicalize()) {
        (Ok(p), Ok(lib)) => p.strip_prefix(lib).map(Path::to_path_buf).ok(),
        _ => None,
    };
    relative.unwrap_or_else(|| path.to_path_buf()).display().to_string()
}

fn list() -> Result<(), CliError> {
    let lib = library();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&lib)
        .map_err(|e| CliError(format!("{}: {e}", lib.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    for path in files {
        let file = GeometryFile::load(&path)?;
        let stem = path.file_stem().unwrap_or_default().to_string_lossy();
        let Some(d) = file.raw.design else { continue };
        let built = lib.join("designs").join(format!("{stem}.toml"));
        let from = if built.exists() {
            format!("built from designs/{stem}.toml")
        } else {
            "fitted to meshes (see README.md)".into()
        };
        say!("{stem:<20} {:<15} {}  [{from}]", d.label, d.name);
        say!("{:<20} source: {}", "", d.source);
    }
    Ok(())
}
