//! `knee implant build|balance|list`: representative designs from their
//! descriptions.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use knee_models::extension::gap_balance::{Balance, FLEXIONS_DEG};
use knee_models::geometry::GeometryFile;
use knee_models::geometry::representative::Description;
use knee_models::params::shipped;
use knee_models::params::write::{edit_toml, replace_file};

use super::CliError;
use super::args::KneeFiles;

/// The implant subcommands.
#[derive(Debug, Subcommand)]
pub enum ImplantCommand {
    /// Build a design's geometry file from its description (data/implants/designs/*.toml).
    Build(BuildArgs),
    /// Place a design on the native knee as a surgeon balances the gaps: restore its
    /// condyles' distal and posterior offsets, then change the insert and move the
    /// femoral component until a collateral is as tight at 0° and 90° as in the native
    /// knee; write `[placement]` into the description (comments kept) and build it.
    Balance(BalanceArgs),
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

/// `knee implant balance`.
#[derive(Debug, Args)]
pub struct BalanceArgs {
    /// The design description, rewritten with its `[placement]`.
    description: PathBuf,
    /// The geometry file to write, as for `build`.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// The ligament group whose strain is balanced.
    #[arg(long, default_value = "MCL")]
    ligament: String,
    /// The knee the design goes into: its `--implant` (default: normal) is the native
    /// geometry whose condyles the design restores and whose rests give the targets.
    #[command(flatten)]
    files: KneeFiles,
}

/// Runs an implant subcommand.
pub fn run(cmd: ImplantCommand) -> Result<(), CliError> {
    match cmd {
        ImplantCommand::Build(a) => build(&a.description, a.output),
        ImplantCommand::Balance(a) => balance(a),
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

fn build(path: &Path, output: Option<PathBuf>) -> Result<(), CliError> {
    let description = Description::load(path)?;
    let name = path
        .file_name()
        .ok_or_else(|| CliError(format!("{}: not a file", path.display())))?;
    let output = match (output, library_of(path)) {
        (Some(o), _) => o,
        (None, Some(lib)) => lib.join(name),
        (None, None) => {
            return Err(CliError(format!(
                "{}: not in a `designs` folder, so give the file to write with -o",
                path.display()
            )));
        }
    };
    let text = description.geometry_text(&shown(path));
    // The file must load as every geometry file does before it replaces anything.
    GeometryFile::parse(&text, &output.display().to_string())?;
    replace_file(&output, &text).map_err(|e| CliError(format!("{}: {e}", output.display())))?;
    say!("wrote {}", output.display());
    Ok(())
}

fn balance(a: BalanceArgs) -> Result<(), CliError> {
    let files = a.files.files()?;
    let description = Description::load(&a.description)?;
    let name = shown(&a.description);
    let balance = Balance::new(&files, &description, &name, &a.ligament)?;
    let [t0, t90] = balance.targets();
    say!(
        "the native knee ({}): {} strain {:.4} at {}°, {:.4} at {}°",
        shipped::shown(&files.implant),
        a.ligament,
        t0,
        FLEXIONS_DEG[0],
        t90,
        FLEXIONS_DEG[1]
    );
    let found = balance.run()?;
    let [m, l] = found.restoring;
    say!(
        "restoring shift (mm, anterior / proximal): medial {:+.2} / {:+.2}, lateral {:+.2} / {:+.2}",
        m[0],
        m[1],
        l[0],
        l[1]
    );
    say!(
        "balanced after {} placements: insert {:+.2} mm, femoral component {:+.2} mm anteriorly; \
         {} strain {:.4} at {}°, {:.4} at {}°",
        found.trials,
        found.insert_mm,
        found.femur_mm,
        a.ligament,
        found.strains[0],
        FLEXIONS_DEG[0],
        found.strains[1],
        FLEXIONS_DEG[1]
    );
    edit_toml(&a.description, |doc| {
        found.placement.write_into(doc);
        Ok(())
    })
    .map_err(|e| CliError(format!("{}: {e}", a.description.display())))?;
    say!("wrote [placement] into {}", a.description.display());
    build(&a.description, a.output)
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
