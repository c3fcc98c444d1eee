//! `knee geometry fit|path|show`.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use knee_models::geometry::{Axis, BODIES, GeometryFile, RawGeometry, SourceDef, Surface, SurfaceDef, SurfaceFrame};
use knee_models::mesh::contact_path::{PathOptions, fit_path, lowest_points, path_to_raw};
use knee_models::mesh::plot::{PlotError, ShowOptions, show_svg};
use knee_models::mesh::region::Region;
use knee_models::mesh::surface_fit::{fit_surface, sample_grid};
use knee_models::mesh::{Mesh, Placement, read_stl};
use knee_models::params::write::replace_file;
use nalgebra::Vector3;

use super::CliError;
use super::args::{PlacementArgs, range, vec3};

/// The geometry subcommands.
#[derive(Debug, Subcommand)]
pub enum GeometryCommand {
    /// Fit a surface's normal angles and height field (degrees 1-5) to a mesh region,
    /// or a polar surface's radius about an axis (`--representation polar`).
    Fit(FitArgs),
    /// Find a femoral mesh's lowest-point contact path over flexion for each condyle.
    Path(PathArgs),
    /// Plot a fitted surface against its mesh (sagittal profile and residual map, SVG).
    Show(ShowArgs),
}

/// The surface axes, shared by `fit` and `show`.
#[derive(Debug, Clone, Args)]
pub struct AxesArgs {
    /// The reference point (TIBREF/FEMREF), body frame, metres; a point on the axis
    /// (along --w) of a polar surface.
    #[arg(long, value_name = "X,Y,Z", value_parser = vec3, allow_hyphen_values = true)]
    reference: Option<[f64; 3]>,
    /// The first in-plane axis (x, y, z, -x, -y, -z); a polar surface's angle zero.
    #[arg(long, allow_hyphen_values = true)]
    u: Option<String>,
    /// The second in-plane axis.
    #[arg(long, allow_hyphen_values = true)]
    w: Option<String>,
    /// The nominal outward normal; a polar surface's angle runs from --u towards it.
    #[arg(long, allow_hyphen_values = true)]
    normal: Option<String>,
}

/// The region, shared by `fit` and `show`.
#[derive(Debug, Clone, Args)]
pub struct RegionArgs {
    /// Local u bounds relative to the reference point, metres (default: the whole mesh).
    #[arg(long, value_name = "MIN,MAX", value_parser = range, allow_hyphen_values = true)]
    u_range: Option<[f64; 2]>,
    /// A polar surface's angle bounds, degrees from --u towards --normal (default: all
    /// round).
    #[arg(long, value_name = "MIN,MAX", value_parser = range, allow_hyphen_values = true, conflicts_with = "u_range")]
    phi_range: Option<[f64; 2]>,
    /// Local w bounds, metres.
    #[arg(long, value_name = "MIN,MAX", value_parser = range, allow_hyphen_values = true)]
    w_range: Option<[f64; 2]>,
    /// Local bounds along the normal axis (a polar surface's radius), metres.
    #[arg(long, value_name = "MIN,MAX", value_parser = range, allow_hyphen_values = true)]
    h_range: Option<[f64; 2]>,
    /// Keep facets whose unit normal has at least this component along the normal axis
    /// (along the outward radius for a polar surface).
    #[arg(long, allow_hyphen_values = true)]
    min_normal: Option<f64>,
    /// Keep every facet in the box, whatever way it faces.
    #[arg(long, conflicts_with = "min_normal")]
    all_facets: bool,
}

/// `knee geometry fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// The STL mesh (binary or ASCII), in metres.
    mesh: PathBuf,
    #[command(flatten)]
    placement: PlacementArgs,
    #[command(flatten)]
    axes: AxesArgs,
    #[command(flatten)]
    region: RegionArgs,
    /// The surface's name in the geometry file.
    #[arg(long, default_value = "surface")]
    name: String,
    /// The body the surface is fixed in.
    #[arg(long, default_value = "tibia", value_parser = BODIES)]
    body: String,
    /// Which fit the model uses: `height` (position-level contact), `angles` (the
    /// seed's), `grid` (a bicubic spline through the mesh; needs --grid-step), or
    /// `polar` (the radius about the axis through --reference along --w).
    #[arg(long, default_value = "height", value_parser = ["height", "angles", "grid", "polar"])]
    representation: String,
    /// Also sample the mesh on a grid of this spacing (m) for a bicubic height field.
    #[arg(long)]
    grid_step: Option<f64>,
    /// Add this to the fitted height (radius), metres: for example 0.0025 for a
    /// cartilage layer over a bone mesh, which on a polar surface is along the
    /// surface normal where the radius varies slowly.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    offset: f64,
    /// Add to (or replace the entry in) an existing OUT instead of overwriting it.
    #[arg(long)]
    merge: bool,
    /// The geometry TOML to write.
    #[arg(short, long)]
    output: PathBuf,
}

/// `knee geometry path`.
#[derive(Debug, Args)]
pub struct PathArgs {
    /// The femoral STL mesh, in metres.
    mesh: PathBuf,
    #[command(flatten)]
    placement: PlacementArgs,
    /// A point on the flexion axis, femoral frame, metres.
    #[arg(long, value_name = "X,Y,Z", value_parser = vec3, allow_hyphen_values = true, default_value = "0,0,0")]
    centre: [f64; 3],
    /// The flexion axis; positive flexion turns the femur by +θ about it (right knee: 0,0,1).
    #[arg(long, value_name = "X,Y,Z", value_parser = vec3, allow_hyphen_values = true, default_value = "0,0,1")]
    axis: [f64; 3],
    /// The tibia's up direction.
    #[arg(long, value_name = "X,Y,Z", value_parser = vec3, allow_hyphen_values = true, default_value = "0,1,0")]
    up: [f64; 3],
    /// Flexion angles FROM,TO,STEP in degrees.
    #[arg(long, value_name = "FROM,TO,STEP", value_parser = vec3, allow_hyphen_values = true, default_value = "0,120,5")]
    flexion_deg: [f64; 3],
    /// Where the two condyles split, along the axis from the centre, metres.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    split: f64,
    /// Average the vertices within this height of the lowest, metres (0: the lowest vertex).
    #[arg(long, default_value_t = 2e-4)]
    band: f64,
    /// Names of the two paths: the side below the split, then the side above.
    #[arg(long, value_delimiter = ',', default_value = "medial,lateral")]
    names: Vec<String>,
    /// The body the paths are fixed in.
    #[arg(long, default_value = "femur", value_parser = BODIES)]
    body: String,
    /// Write a natural cubic spline through the samples instead of the fitted polynomials.
    #[arg(long)]
    spline: bool,
    /// Add to an existing OUT instead of overwriting it.
    #[arg(long)]
    merge: bool,
    /// The geometry TOML to write.
    #[arg(short, long)]
    output: PathBuf,
}

/// `knee geometry show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// The geometry TOML.
    geometry: PathBuf,
    /// The mesh to compare with.
    mesh: PathBuf,
    /// The surface to show (default: the only one in the file).
    #[arg(long)]
    surface: Option<String>,
    /// Placement of the mesh (default: the surface's `source`).
    #[command(flatten)]
    placement: PlacementArgs,
    #[command(flatten)]
    region: RegionArgs,
    /// The sagittal slice's local w, metres.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    slice_w: f64,
    /// Half-width of the slice, metres.
    #[arg(long, default_value_t = 1e-3)]
    half_width: f64,
    /// The SVG to write.
    #[arg(short, long)]
    output: PathBuf,
}

/// Runs a geometry subcommand.
pub fn run(cmd: GeometryCommand) -> Result<(), CliError> {
    match cmd {
        GeometryCommand::Fit(a) => fit(a),
        GeometryCommand::Path(a) => path(a),
        GeometryCommand::Show(a) => show(a),
    }
}

fn axis(flag: &str, s: &Option<String>, default: Axis) -> Result<Axis, CliError> {
    match s {
        None => Ok(default),
        Some(s) => {
            Axis::parse(s).ok_or_else(|| CliError(format!("--{flag}: `{s}` is not an axis (x, y, z, -x, -y or -z)")))
        }
    }
}

fn load_mesh(path: &Path) -> Result<Mesh, CliError> {
    let mesh = read_stl(path)?;
    if mesh.is_empty() {
        return Err(CliError(format!("{}: the mesh has no triangles", path.display())));
    }
    Ok(mesh)
}

/// The region to fit or show: the flags, else the surface's `source` (`base`), else the
/// whole placed mesh (all round for a polar one) with normals facing by 0.5.
fn region_for(
    frame: SurfaceFrame,
    polar: bool,
    mesh: &Mesh,
    r: &RegionArgs,
    base: Option<&SourceDef>,
) -> Result<Region, CliError> {
    if polar && r.u_range.is_some() {
        return Err(CliError(
            "--u-range: a polar surface's first coordinate is its angle; use --phi-range (degrees)".into(),
        ));
    }
    if !polar && r.phi_range.is_some() {
        return Err(CliError(
            "--phi-range: only a polar surface (--representation polar) has an angle; use --u-range".into(),
        ));
    }
    let (lo, hi) = mesh.bounds().unwrap_or_default();
    let corners = [lo, hi];
    let local: Vec<Vector3<f64>> = (0..8)
        .map(|k| Vector3::new(corners[k & 1].x, corners[(k >> 1) & 1].y, corners[(k >> 2) & 1].z))
        .map(|p| frame.to_local(&p))
        .collect();
    let span = |i: usize| {
        let v = local.iter().map(|p| p[i]);
        [
            v.clone().fold(f64::INFINITY, f64::min),
            v.fold(f64::NEG_INFINITY, f64::max),
        ]
    };
    let base_region = base.and_then(|b| b.region);
    let whole_u = if polar { [-PI, PI] } else { span(0) };
    let base_u = base_region.map(|b| [b[0], b[1]]).unwrap_or(whole_u);
    let base_w = base_region.map(|b| [b[2], b[3]]).unwrap_or_else(|| span(1));
    let base_min = match base {
        Some(b) if b.region.is_some() => b.min_normal,
        _ => Some(0.5),
    };
    let u = match r.phi_range {
        Some([a, b]) => [a.to_radians(), b.to_radians()],
        None => r.u_range.unwrap_or(base_u),
    };
    Ok(Region {
        frame,
        polar,
        u,
        w: r.w_range.unwrap_or(base_w),
        h: r.h_range.or(base.and_then(|b| b.h_range)),
        min_normal: if r.all_facets { None } else { r.min_normal.or(base_min) },
    })
}

fn existing(output: &Path, merge: bool) -> Result<RawGeometry, CliError> {
    if merge && output.exists() {
        Ok(GeometryFile::load(output)?.raw)
    } else {
        Ok(RawGeometry::default())
    }
}

fn write_geometry(output: &Path, header: &str, raw: &RawGeometry) -> Result<(), CliError> {
    let body = toml::to_string(raw).map_err(|e| CliError(format!("{}: {e}", output.display())))?;
    // The written file must load back; check before writing so a bad fit never lands.
    GeometryFile::parse(&body, &output.display().to_string())?;
    replace_file(output, &format!("{header}{body}")).map_err(|e| CliError(format!("{}: {e}", output.display())))
}

const NOTICE: &str = "# Units: metres and radians. Written by `knee geometry`.\n";

fn fit(a: FitArgs) -> Result<(), CliError> {
    let mesh_name = a.mesh.display().to_string();
    let placement = a.placement.placement(Placement::default());
    let mesh = placement.place(&load_mesh(&a.mesh)?);
    let frame = SurfaceFrame::new(
        Vector3::from(a.axes.reference.unwrap_or_default()),
        axis("u", &a.axes.u, Axis::X)?,
        axis("w", &a.axes.w, Axis::Z)?,
        axis("normal", &a.axes.normal, Axis::Y)?,
    )
    .ok_or_else(|| CliError("--u, --w and --normal must be three different axes".into()))?;
    let polar = a.representation == "polar";
    if polar && a.grid_step.is_some() {
        return Err(CliError(
            "--grid-step: a polar fit has no grid sampling; drop it or use another --representation".into(),
        ));
    }
    if !a.offset.is_finite() {
        return Err(CliError(format!(
            "--offset: `{}` is not a finite number of metres",
            a.offset
        )));
    }
    let region = region_for(frame, polar, &mesh, &a.region, None)?;
    let mut fit = fit_surface(&mesh, &region).map_err(|e| CliError(format!("{mesh_name}: {e}")))?;
    fit.offset = a.offset;
    let report = fit.report(&a.name, "# ");
    print!("{}", fit.report(&a.name, ""));
    let mut entry = fit.to_raw(&a.body, &a.representation, Some(&mesh_name), &placement);
    match a.grid_step {
        Some(step) => {
            let mut grid = sample_grid(&mesh, &region, step).map_err(|e| CliError(format!("{mesh_name}: {e}")))?;
            grid.heights.iter_mut().flatten().for_each(|h| *h += a.offset);
            say!("grid: {} × {} nodes, {step} m apart", grid.u.len(), grid.w.len());
            entry.grid = Some(grid);
        }
        None if a.representation == "grid" => {
            return Err(CliError("--representation grid needs --grid-step".into()));
        }
        None => {}
    }
    let mut raw = existing(&a.output, a.merge)?;
    raw.surfaces.insert(a.name.clone(), entry);
    write_geometry(
        &a.output,
        &format!("{NOTICE}# Fitted to {mesh_name}.\n{report}\n"),
        &raw,
    )?;
    say!("wrote {}", a.output.display());
    Ok(())
}

fn path(a: PathArgs) -> Result<(), CliError> {
    let mesh_name = a.mesh.display().to_string();
    if a.names.len() != 2 {
        return Err(CliError(format!(
            "--names: expected two names, found {}",
            a.names.len()
        )));
    }
    let [from, to, step] = a.flexion_deg;
    if step <= 0.0 || to < from {
        return Err(CliError("--flexion-deg: needs FROM <= TO and STEP > 0".into()));
    }
    let count = ((to - from) / step + 1e-9).floor() as usize + 1;
    if count > 100_000 {
        return Err(CliError("--flexion-deg: more than 100000 angles".into()));
    }
    let thetas: Vec<f64> = (0..count).map(|k| (from + step * k as f64).to_radians()).collect();
    let mesh = a.placement.placement(Placement::default()).place(&load_mesh(&a.mesh)?);
    let opts = PathOptions {
        centre: a.centre.into(),
        axis: a.axis.into(),
        up: a.up.into(),
        thetas: thetas.clone(),
        split: a.split,
        band: a.band,
    };
    let sides = lowest_points(&mesh, &opts).map_err(|e| CliError(format!("{mesh_name}: {e}")))?;
    let mut raw = existing(&a.output, a.merge)?;
    let mut header = format!("{NOTICE}# Lowest-point paths of {mesh_name}.\n");
    for (name, points) in a.names.iter().zip(&sides) {
        let fits = fit_path(&thetas, points).ok_or_else(|| {
            CliError(format!(
                "{mesh_name}: too few flexion angles to fit `{name}` (need 3 or more)"
            ))
        })?;
        let mut block = format!("path `{name}` ({} angles):\n", thetas.len());
        for (c, t) in ["x", "y", "z"].iter().zip(&fits) {
            let figures: Vec<String> = t
                .fits
                .iter()
                .map(|f| format!("d{} R² {:.6} rms {:.4} mm", f.degree, f.r2, f.rms * 1e3))
                .collect();
            let _ = writeln!(
                block,
                "  {c}: chosen degree {}; {}",
                t.best().degree,
                figures.join("; ")
            );
        }
        print!("{block}");
        for line in block.lines() {
            let _ = writeln!(header, "# {line}");
        }
        raw.paths
            .insert(name.clone(), path_to_raw(&a.body, &thetas, points, &fits, a.spline));
    }
    write_geometry(&a.output, &format!("{header}\n"), &raw)?;
    say!("wrote {}", a.output.display());
    Ok(())
}

fn show(a: ShowArgs) -> Result<(), CliError> {
    let geo = GeometryFile::load(&a.geometry)?;
    let name = match &a.surface {
        Some(n) => n.clone(),
        None => match geo.surfaces().keys().collect::<Vec<_>>().as_slice() {
            [only] => (*only).clone(),
            [] => return Err(CliError(format!("{}: the file has no surfaces", a.geometry.display()))),
            many => {
                let list: Vec<&str> = many.iter().map(|s| s.as_str()).collect();
                return Err(CliError(format!(
                    "{}: several surfaces ({}); choose one with --surface",
                    a.geometry.display(),
                    list.join(", ")
                )));
            }
        },
    };
    let surface = geo.surface(&name)?;
    let source = geo
        .raw
        .surfaces
        .get(&name)
        .and_then(|s| s.source.clone())
        .unwrap_or_default();
    let placement = a.placement.placement(Placement {
        rotation_deg: source.rotation_deg,
        translation: source.translation,
    });
    let mesh = placement.place(&load_mesh(&a.mesh)?);
    let polar = matches!(surface, SurfaceDef::Polar(_));
    let region = region_for(surface.frame().clone(), polar, &mesh, &a.region, Some(&source))?;
    let opts = ShowOptions {
        region,
        slice_w: a.slice_w,
        half_width: a.half_width,
        title: name.clone(),
        offset: source.offset.unwrap_or(0.0),
    };
    let summary = show_svg(surface, &mesh, &opts, &a.output).map_err(|e| match e {
        // A drawing error is about the output, which its message names already.
        PlotError::Draw { .. } => CliError(e.to_string()),
        _ => CliError(format!("{}: {e}", a.mesh.display())),
    })?;
    if summary.height_residuals {
        say!(
            "{name}: {} facets, {} residual rms {:.4} mm, max {:.4} mm; {} profile points",
            summary.facets,
            if polar { "radius" } else { "height" },
            summary.rms * 1e3,
            summary.max_abs * 1e3,
            summary.slice_points
        );
    } else {
        say!(
            "{name}: {} facets, normal angle error rms {:.3}°, max {:.3}°; {} profile points",
            summary.facets,
            summary.rms.to_degrees(),
            summary.max_abs.to_degrees(),
            summary.slice_points
        );
    }
    say!("wrote {}", a.output.display());
    Ok(())
}
