//! One function per capability: the input (a path or a dict) read by the
//! CLI's reader, the library call with the GIL released, and the report as
//! the CLI's `--json` text.

use crate::inputs::Input;
use crate::{input_error, json_of, py_err};
use fixel_host::deform::report::Request;
use fixel_host::deform::{Graph, Kind};
use fixel_host::error::{CliError, input_err};
use fixel_host::io::{self, Format, part_file};
use fixel_host::part::{PartFile, Shape};
use fixel_host::regions::report::{Options as RegionsOptions, curve_report, polygon_report};
use fixel_host::rigid::analysis::{self, Options};
use fixel_host::rigid::grasp::{GRASP_KEYS, GraspIn};
use fixel_host::service::catalog;
use pyo3::prelude::*;
use std::path::PathBuf;

/// Runs `f` without the GIL and turns its error into the Python exception.
fn released<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, CliError> + Send,
) -> PyResult<T> {
    py.detach(f).map_err(py_err)
}

/// A grasp file's fields (`fixel closure` and `fixel elastic` read the
/// same), unknown top-level keys refused; normals negated with `outward`.
pub fn grasp_in(input: &Input, outward: bool) -> Result<GraspIn, CliError> {
    let mut g: GraspIn = match input {
        Input::File(p) => io::load_known(p, &GRASP_KEYS)?,
        Input::Text(t) => {
            let g = io::from_json_str(t)?;
            io::reject_unknown_keys(t, Format::Json, &GRASP_KEYS)?;
            g
        }
    };
    if outward {
        g.flip_normals();
    }
    Ok(g)
}

/// `fixel closure FILE --json`: the full report of one grasp.
#[pyfunction]
#[pyo3(signature = (grasp, *, normalize=false, epsilon=true,
    epsilon_budget=fixel_core::DEFAULT_EPSILON_BUDGET, outward_normals=false))]
pub fn analyse_grasp(
    py: Python<'_>,
    grasp: Bound<'_, PyAny>,
    normalize: bool,
    epsilon: bool,
    epsilon_budget: u64,
    outward_normals: bool,
) -> PyResult<String> {
    let input = Input::of(&grasp)?;
    let opts = Options {
        normalize,
        epsilon,
        epsilon_budget,
    };
    let r = released(py, || {
        let g = grasp_in(&input, outward_normals)?;
        analysis::analyse(&g, &opts).map_err(|e| CliError::from(e).at(&input.place()))
    })?;
    json_of(&r)
}

/// `fixel elastic FILE --json`.
#[pyfunction]
#[pyo3(signature = (grasp, *, normalize=false))]
pub fn elastic(py: Python<'_>, grasp: Bound<'_, PyAny>, normalize: bool) -> PyResult<String> {
    use fixel_host::elastic::analysis::analyse;
    let input = Input::of(&grasp)?;
    let r = released(py, || {
        let (text, path) = input.text()?;
        let e = io::parse_elastic(&text, &path)?;
        analyse(&e, normalize).map_err(|e| CliError::from(e).at(&input.place()))
    })?;
    json_of(&r)
}

/// `fixel design FILE --json`.
#[pyfunction]
#[pyo3(signature = (problem, *, normalize=false))]
pub fn design(py: Python<'_>, problem: Bound<'_, PyAny>, normalize: bool) -> PyResult<String> {
    use fixel_host::elastic::design::{DesignIn, analyse};
    let input = Input::of(&problem)?;
    let r = released(py, || {
        let d: DesignIn = input.parse()?;
        analyse(&d, normalize).map_err(|e| CliError::from(e).at(&input.place()))
    })?;
    json_of(&r)
}

/// `fixel deform PART --json`: the two-jaw grasp of a deformable part.
#[pyfunction]
#[pyo3(signature = (part, *, pair=None, at=None, curve=50,
    samples=fixel_host::deform::grasp::DEFAULT_SAMPLES,
    max_exact=fixel_host::deform::grasp::DEFAULT_MAX_EXACT, expanding=false,
    graph="eight", pad=None, strain_radius=None, size=None, refine=true,
    max_memory=None, per_pair=false, converge=None))]
#[allow(clippy::too_many_arguments)]
pub fn deform(
    py: Python<'_>,
    part: Bound<'_, PyAny>,
    pair: Option<[f64; 4]>,
    at: Option<Vec<f64>>,
    curve: usize,
    samples: usize,
    max_exact: usize,
    expanding: bool,
    graph: &str,
    pad: Option<f64>,
    strain_radius: Option<f64>,
    size: Option<f64>,
    refine: bool,
    max_memory: Option<f64>,
    per_pair: bool,
    converge: Option<usize>,
) -> PyResult<String> {
    let input = Input::of(&part)?;
    let mut req = Request::default();
    req.options.kind = if expanding {
        Kind::Expanding
    } else {
        Kind::Contracting
    };
    req.options.graph = match graph {
        "eight" => Graph::Eight,
        "four" => Graph::Four,
        g => {
            return Err(input_error(format!(
                "graph: `{g}` is not one of eight, four"
            )));
        }
    };
    req.options.pad = pad;
    req.options.strain_radius = strain_radius.or(pad.map(|w| 0.5 * w));
    if let Some(g) = max_memory {
        if !(g.is_finite() && g > 0.0) {
            return Err(input_error(format!(
                "max_memory: must be a positive number of GB, got {g}"
            )));
        }
        req.options.memory_limit = (g * 1e9) as u64;
    }
    if let Some(c) = converge.filter(|c| !(1..=12).contains(c)) {
        return Err(input_error(format!(
            "converge: must be 1..=12 levels, got {c}"
        )));
    }
    if at.iter().flatten().any(|x| !x.is_finite()) {
        return Err(input_error("at: every separation must be a finite number"));
    }
    req.pair = pair.map(|p| [[p[0], p[1]], [p[2], p[3]]]);
    req.at = at.unwrap_or_default();
    (req.curve, req.samples, req.max_exact) = (curve, samples, max_exact);
    (req.per_pair, req.converge, req.size, req.refine) = (per_pair, converge, size, refine);
    let r = released(py, || {
        let pf: PartFile = input.parse()?;
        let dir = input.dir();
        let pins: Vec<[f64; 2]> = req.pair.map(|p| p.to_vec()).unwrap_or_default();
        let mesh_at = |size: Option<f64>| part_file::mesh_part(&pf, &dir, size, &pins);
        let d = fixel_host::deform::report::deform(&pf, &req, mesh_at, |_, _, _| {});
        Ok(d.map_err(|e: CliError| e.at(&input.place()))?.report)
    })?;
    json_of(&r)
}

/// `fixel regions PART --json`: independent regions of four frictionless
/// fingers on a curved or polygonal part.
#[pyfunction]
#[pyo3(signature = (part, *, start=None, half_width=None, maximize=false, budget=20_000, edges=None))]
pub fn regions(
    py: Python<'_>,
    part: Bound<'_, PyAny>,
    start: Option<(f64, f64)>,
    half_width: Option<f64>,
    maximize: bool,
    budget: usize,
    edges: Option<[usize; 4]>,
) -> PyResult<String> {
    let input = Input::of(&part)?;
    let opts = RegionsOptions {
        start,
        half_width,
        maximize,
        budget,
        edges,
    };
    let r = released(py, || {
        let place = input.place();
        let pf: PartFile = input.parse()?;
        let at = |e: CliError| e.at(&place);
        match pf.shape().map_err(|e| at(e.into()))? {
            Shape::Curve(bd) => {
                if edges.is_some() {
                    return Err(input_err(
                        "edges: edge indices are for polygons; this part is a curve (use start)",
                    ));
                }
                let kind = pf.curve.as_ref().map_or("curve", |c| c.kind());
                Ok(curve_report(&bd, kind, &opts).map_err(|e| at(e.into()))?.0)
            }
            Shape::Polygon(poly) => {
                if start.is_some() {
                    return Err(input_err(
                        "start: a start (u_h0, u_k0) is for curved parts; this part is a polygon (use edges)",
                    ));
                }
                polygon_report(&poly, &opts).map_err(|e| at(e.into()))
            }
        }
    })?;
    json_of(&r)
}

/// `fixel vgrip PART --json`: every v-grip of a polygonal part (a part
/// file, a dict, or a DXF drawing's `layer`).
#[pyfunction]
#[pyo3(signature = (part, *, jaw_radius=None, method="auto", layer=None))]
pub fn vgrip(
    py: Python<'_>,
    part: Bound<'_, PyAny>,
    jaw_radius: Option<f64>,
    method: &str,
    layer: Option<String>,
) -> PyResult<String> {
    use fixel_host::vgrip::Method;
    use fixel_host::vgrip::report::analyse;
    let input = Input::of(&part)?;
    let method = match method {
        "auto" => Method::Auto,
        "brute" => Method::Brute,
        "wedge" => Method::Wedge,
        m => {
            return Err(input_error(format!(
                "method: `{m}` is not one of auto, brute, wedge"
            )));
        }
    };
    if let Some(x) = jaw_radius.filter(|x| !part_file::valid_radius(*x)) {
        return Err(input_error(format!(
            "jaw_radius: must be a finite number >= 0, got {x}"
        )));
    }
    let r = released(py, || {
        let (poly, file_r) = match &input {
            Input::File(p) => part_file::load_polygon(p, layer.as_deref())?,
            Input::Text(_) => {
                let pf: PartFile = input.parse()?;
                let poly = pf
                    .polygon()
                    .map_err(|e| CliError::from(e).at(crate::inputs::DICT))?;
                (poly, pf.jaw_radius)
            }
        };
        Ok(analyse(&poly, jaw_radius.or(file_r).unwrap_or(0.0), method).0)
    })?;
    json_of(&r)
}

/// `fixel unilateral SHEET --json`: a unilateral fixture for a sheet part.
#[pyfunction]
#[pyo3(signature = (sheet, *, max_supports=None, branching=None, max_nodes=None, max_memory=None))]
pub fn unilateral(
    py: Python<'_>,
    sheet: Bound<'_, PyAny>,
    max_supports: Option<usize>,
    branching: Option<usize>,
    max_nodes: Option<usize>,
    max_memory: Option<f64>,
) -> PyResult<String> {
    use fixel_host::sheet::{SheetFile, plan};
    let input = Input::of(&sheet)?;
    if let Some(g) = max_memory.filter(|g| !(g.is_finite() && *g > 0.0)) {
        return Err(input_error(format!(
            "max_memory: must be a positive number of GB, got {g}"
        )));
    }
    let fx = released(py, || {
        let mut s: SheetFile = input.parse()?;
        if let Some(m) = max_supports {
            s.search.max_supports = m;
        }
        if let Some(b) = branching {
            s.search.branching = b;
        }
        if let Some(n) = max_nodes {
            s.search.max_nodes = n;
        }
        if let Some(g) = max_memory {
            s.search.max_memory = g;
        }
        plan(&s, &|_| {}, &|_| {}).map_err(|e| CliError::from(e).at(&input.place()))
    })?;
    json_of(&fx)
}

/// A part's polygon from a part file or a DXF drawing (arcs flattened):
/// `(outer, holes, jaw_radius)`.
#[pyfunction]
#[pyo3(signature = (path, *, layer=None))]
#[allow(clippy::type_complexity)]
pub fn read_polygon(
    py: Python<'_>,
    path: PathBuf,
    layer: Option<String>,
) -> PyResult<(Vec<[f64; 2]>, Vec<Vec<[f64; 2]>>, Option<f64>)> {
    let (poly, r) = released(py, || part_file::load_polygon(&path, layer.as_deref()))?;
    Ok((poly.outer, poly.holes, r))
}

/// A triangle mesh from a Gmsh `.msh` file (2.2 or 4.1): `(nodes, triangles)`.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn read_mesh(py: Python<'_>, path: PathBuf) -> PyResult<(Vec<[f64; 2]>, Vec<[usize; 3]>)> {
    let m = released(py, || io::gmsh::read_mesh_file(&path))?;
    Ok((m.nodes, m.tris))
}

/// A catalog, read and checked once (every part file is read when it
/// loads): what a worker of a distributed run keeps, so that a task per
/// part does not read the whole catalog again.
#[pyclass(frozen, module = "fixel._fixel")]
pub struct Catalog {
    path: PathBuf,
    entries: Vec<fixel_host::service::PartEntry>,
}

#[pymethods]
impl Catalog {
    /// Reads and checks the catalog (`fixel plan`'s reader).
    #[new]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let entries = released(py, || io::load_catalog(&path))?;
        Ok(Catalog { path, entries })
    }

    fn __len__(&self) -> usize {
        self.entries.len()
    }

    /// The parts: `(id, name, planner)` in catalog order.
    fn parts(&self) -> Vec<(u32, String, &'static str)> {
        self.entries
            .iter()
            .map(|e| (e.id, e.name.clone(), e.planned.kind()))
            .collect()
    }

    /// The row (`fixel plan`'s JSON line) of the part at `index`.
    fn plan(&self, py: Python<'_>, index: usize) -> PyResult<String> {
        let row = released(py, || {
            let e = self.entries.get(index).ok_or_else(|| {
                input_err(format!(
                    "{}: no part at index {index} ({} parts)",
                    self.path.display(),
                    self.entries.len()
                ))
            })?;
            Ok(catalog::plan_row(e, index))
        })?;
        json_of(&row)
    }

    /// Every part's row, planned on `threads` threads (default: all cores).
    #[pyo3(signature = (*, threads=None))]
    fn plan_all(&self, py: Python<'_>, threads: Option<usize>) -> PyResult<Vec<String>> {
        let threads =
            threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let rows = py.detach(|| catalog::plan_all(&self.entries, threads, |_, _| {}));
        rows.iter().map(json_of).collect()
    }
}

/// The length unit named `units`.
fn units_of(units: &str) -> PyResult<fixel_host::solid::Units> {
    fixel_host::solid::Units::parse(units)
        .ok_or_else(|| input_error(format!("units: `{units}` is not one of mm, cm, m, in")))
}

/// `fixel grasp MESH --json`: grasps sampled on a closed STL/OBJ mesh,
/// ranked (every option `None` takes the CLI's default).
#[pyfunction]
#[pyo3(signature = (mesh, *, units="mm", fingers=None, samples=None, attempts=None,
    contact=None, mu=None, edges=None, radius=None, torsion=None, axis=None,
    max_width=None, torque_scale=None, trials=None, position_sigma=None,
    rotation_sigma=None, mu_sigma=None, robust_epsilon=false, seed=None,
    threads=None, top=None))]
#[allow(clippy::too_many_arguments)]
pub fn grasp_mesh(
    py: Python<'_>,
    mesh: PathBuf,
    units: &str,
    fingers: Option<usize>,
    samples: Option<usize>,
    attempts: Option<usize>,
    contact: Option<&str>,
    mu: Option<f64>,
    edges: Option<u8>,
    radius: Option<f64>,
    torsion: Option<f64>,
    axis: Option<[f64; 3]>,
    max_width: Option<f64>,
    torque_scale: Option<f64>,
    trials: Option<usize>,
    position_sigma: Option<f64>,
    rotation_sigma: Option<f64>,
    mu_sigma: Option<f64>,
    robust_epsilon: bool,
    seed: Option<u64>,
    threads: Option<usize>,
    top: Option<usize>,
) -> PyResult<String> {
    use fixel_host::cmd::grasp::{sample_err, solid_err};
    use fixel_host::sampling::{Ask, Contact, report::report, sample};
    let units = units_of(units)?;
    let contact = match contact {
        None => None,
        Some(c) => Some(Contact::parse(c).ok_or_else(|| {
            input_error(format!(
                "contact: `{c}` is not one of coulomb, soft-finger, soft-patch"
            ))
        })?),
    };
    let ask = Ask {
        fingers,
        samples,
        attempts,
        contact,
        mu,
        edges,
        radius,
        torsion,
        axis,
        max_width,
        torque_scale,
        trials,
        position_sigma,
        rotation_sigma,
        mu_sigma,
        robust_epsilon,
        seed,
        threads,
    };
    let r = released(py, || {
        let solid = fixel_host::solid::Solid::load(&mesh, units).map_err(solid_err)?;
        let req = ask.request(&solid).map_err(sample_err)?;
        let sampled = sample(&solid, &req, &|_, _, _| {}).map_err(sample_err)?;
        let name = mesh.display().to_string();
        Ok(report(
            &solid,
            &name,
            &req,
            &sampled,
            top.unwrap_or(usize::MAX),
        ))
    })?;
    json_of(&r)
}

/// `fixel design MESH --json`: a fixture on a closed STL/OBJ mesh, from
/// 3-2-1 datum sites (`sites="321"`) or sites sampled over the surface.
#[pyfunction]
#[pyo3(signature = (mesh, *, units="mm", sites="321", site_count=40, seed=0,
    loads=None, clamp_force=None, supports=None, regions=None))]
#[allow(clippy::too_many_arguments)]
pub fn design_mesh(
    py: Python<'_>,
    mesh: PathBuf,
    units: &str,
    sites: &str,
    site_count: usize,
    seed: u64,
    loads: Option<Vec<Vec<f64>>>,
    clamp_force: Option<f64>,
    supports: Option<usize>,
    regions: Option<String>,
) -> PyResult<String> {
    use fixel_host::cmd::grasp::solid_err;
    use fixel_host::elastic::sites::{Layout, MAX_SITES, MeshDesign, design_on_mesh};
    let units = units_of(units)?;
    let layout = match (regions, sites) {
        (Some(text), _) => Layout::Regions(io::from_json_str(&text).map_err(py_err)?),
        (None, sites) => match sites {
            "321" => Layout::ThreeTwoOne,
            "sample" if (7..=MAX_SITES).contains(&site_count) => Layout::Sampled(site_count),
            "sample" => {
                return Err(input_error(format!(
                    "site_count: must be 7..={MAX_SITES}, got {site_count}"
                )));
            }
            s => {
                return Err(input_error(format!(
                    "sites: `{s}` is not one of 321, sample"
                )));
            }
        },
    };
    if let Some(w) = loads.iter().flatten().find(|w| w.len() != 6) {
        return Err(input_error(format!(
            "loads: every load has 6 numbers, got {}",
            w.len()
        )));
    }
    let ask = MeshDesign {
        layout,
        seed,
        loads: loads.unwrap_or_default(),
        clamp_force,
        supports,
    };
    let r = released(py, || {
        let solid = fixel_host::solid::Solid::load(&mesh, units).map_err(solid_err)?;
        let place = mesh.display().to_string();
        design_on_mesh(&solid, &place, &ask).map_err(|m| input_err(format!("{place}: {m}")))
    })?;
    json_of(&r)
}
