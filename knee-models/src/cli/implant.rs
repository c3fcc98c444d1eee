//! `knee implant build|list`: representative designs from their descriptions.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use knee_models::geometry::GeometryFile;
use knee_models::geometry::representative::Description;
use knee_models::params::shipped;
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
    /// The geometry file to write (default, for a description in a `designs` folder: the
    /// folder above it, as data/implants/designs/NAME.toml builds data/implants/NAME.toml,
    /// where `--implant NAME` finds it).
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

/// The folder of the shipped designs' geometry files.
fn library() -> PathBuf {
    shipped::root().join("implants")
}

/// The library a description in its `designs` folder belongs to.
fn library_of(description: &Path) -> Option<&Path> {
    let designs = description.parent()?;
    (designs.file_name()? == "designs").then(|| designs.parent())?
}

fn build(a: BuildArgs) -> Result<(), CliError> {
    let description = Description::load(&a.description)?;
    let name = a
        .description
        .file_name()
        .ok_or_else(|| CliError(format!("{}: not a file", a.description.display())))?;
    let output = match (a.output, library_of(&a.description)) {
        (Some(o), _) => o,
        (None, Some(lib)) => lib.join(name),
        (None, None) => {
            return Err(CliError(format!(
                "{}: not in a `designs` folder, so give the file to write with -o",
                a.description.display()
            )));
        }
    };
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
    match (library_of(path), path.file_name()) {
        (Some(_), Some(name)) => format!("designs/{}", name.to_string_lossy()),
        _ => path.display().to_string(),
    }
}

fn list() -> Result<(), CliError> {
    let lib = library();
    let stems = shipped::toml_stems(&lib);
    if stems.is_empty() {
        return Err(CliError(format!(
            "{}: no geometry files",
            shipped::resolve(&lib).display()
        )));
    }
    for stem in stems {
        let file = GeometryFile::load(lib.join(format!("{stem}.toml")))?;
        let Some(d) = file.raw.design else { continue };
        let built = lib.join("designs").join(format!("{stem}.toml"));
        let from = if shipped::exists(&built) {
            format!("built from designs/{stem}.toml")
        } else {
            "fitted to meshes (see README.md)".into()
        };
        say!("{stem:<20} {:<15} {}  [{from}]", d.label, d.name);
        say!("{:<20} source: {}", "", d.source);
    }
    Ok(())
}
