//! The flags of `slipcert frontier` (bisection, `--nonlinear` and `--map`), shared by the
//! command's two runners ([`super`] and [`super::map`]).

use std::path::PathBuf;

use clap::Args;

use super::super::certify::{ModelArgs, ObjectiveArg};
use super::super::equilibrium::parse_range;
use super::super::shard::ShardArgs;
use slipcert::certificate::basis::Basis;
use slipcert::embedding::Embedding;

/// Arguments of `slipcert frontier`.
#[derive(Debug, Clone, Args)]
pub struct FrontierArgs {
    /// Gains and box (its M_σ is the upper end of the search unless --max is given).
    #[command(flatten)]
    pub model: ModelArgs,
    /// Upper end of the M_σ search interval [default: the box's M_σ].
    #[arg(long, allow_negative_numbers = true, value_parser = super::super::args::parse_positive)]
    pub max: Option<f64>,
    /// Which certificate must exist: Lemma 1 (existence is decided: infeasibility is a
    /// proof) or the invariant ellipsoid (a failed search is not a proof).
    #[arg(long, value_enum, default_value_t = FrontierMethod::Lemma1)]
    pub method: FrontierMethod,
    /// Relative width of the final bracket.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true, value_parser = super::super::args::parse_positive)]
    pub tol: f64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The admissibility map (--map and its flags).
    #[command(flatten)]
    pub map: MapArgs,
    /// A straight line at this speed: the box v_ref = V, ω_ref = 0 (instead of --mu, --mv,
    /// --momega).
    #[arg(long, value_name = "V", allow_negative_numbers = true, conflicts_with_all = ["mu", "mv", "momega"])]
    pub vref: Option<f64>,
    /// Shell certificates V = z(e)ᵀPz(e) proven on the true dynamics (replaces --method,
    /// --embedding and --tol): the continuation in M_σ from the E1 seed, quadratic first,
    /// then lifted into --lift when the quadratic stalls, then into --then when that stalls.
    /// Long for the paper's boxes.
    #[arg(long)]
    pub nonlinear: bool,
    /// With --nonlinear: the richer basis the stalled quadratic is lifted into.
    #[arg(long, value_enum, default_value_t = LiftArg::Quartic, requires = "nonlinear")]
    pub lift: LiftArg,
    /// With --nonlinear: the class the stalled quartic is lifted into in turn (sextic: z is the
    /// quartic's plus the ten cubic monomials; its SDPs take 30–200 s each) [default: sextic
    /// with --lift quartic, none otherwise].
    #[arg(long, value_enum, value_name = "CLASS", requires = "nonlinear")]
    pub then: Option<ThenArg>,
    /// With --nonlinear: budget of SDP solves for the whole walk (each solve is followed by
    /// a proof).
    #[arg(long, default_value_t = 400, value_name = "N", requires = "nonlinear")]
    pub budget: usize,
    /// With --nonlinear: stop after this many seconds of wall-clock time and report what was
    /// proven by then (a partial answer: the last proven M_σ and its certificate).
    #[arg(long, value_name = "SECONDS", requires = "nonlinear")]
    pub time_limit: Option<f64>,
    /// With --nonlinear: one line per attempted step on stderr (M_σ, α, trust region, SDP status,
    /// verdict, cells, seconds) instead of the progress line.
    #[arg(long, requires = "nonlinear")]
    pub verbose: bool,
    // `--out FILE` (with --nonlinear: the last proven certificate) and `--quiet` are the
    // map's (`args.map.shard.out`, `args.map.quiet`): one flag each for the whole command.
}

/// `--lift` of `frontier --nonlinear`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LiftArg {
    /// z = (1, e, all six quadratic monomials): V quartic.
    Quartic,
    /// z = (1, e1, e2, e3, e1e3, e2e3, e3²).
    Lifted,
    /// Quadratic only.
    None,
}

impl LiftArg {
    /// The basis (`None`: quadratic only).
    pub fn basis(self) -> Option<Basis> {
        match self {
            LiftArg::Quartic => Some(Basis::Quartic),
            LiftArg::Lifted => Some(Basis::Lifted),
            LiftArg::None => None,
        }
    }
}

/// `--then` of `frontier --nonlinear`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ThenArg {
    /// The quartic's z plus the ten cubic monomials (n = 20): V sextic.
    Sextic,
    /// No further class.
    None,
}

impl ThenArg {
    /// The basis (`None`: no further class).
    pub fn basis(self) -> Option<Basis> {
        match self {
            ThenArg::Sextic => Some(Basis::Sextic),
            ThenArg::None => None,
        }
    }
}

/// `--method` of `frontier`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrontierMethod {
    /// Lemma 1 (common quadratic Lyapunov function).
    Lemma1,
    /// Invariant ellipsoid.
    Ellipsoid,
}

/// The flags of `frontier --map` (the gains, μ, M_ω, --method, --embedding, --max, --tol and --json are
/// frontier's).
#[derive(Debug, Clone, Args)]
pub struct MapArgs {
    /// The admissibility map over M_v (instead of one frontier): per M_v the largest M_σ of each
    /// certificate kind (--method on --embedding, plus --also, plus --target).
    #[arg(long)]
    pub map: bool,
    /// The M_v axis LO,HI of the map (LO ≥ μ) [default: μ to the box's M_v].
    #[arg(long, value_parser = parse_range)]
    pub mv_range: Option<(f64, f64)>,
    /// M_v grid points of the map.
    #[arg(long, default_value_t = 20)]
    pub nmv: usize,
    /// M_σ grid points of the map (max/n, 2 max/n, …, max; refined by bisection to --tol).
    #[arg(long, default_value_t = 20)]
    pub nms: usize,
    /// More kinds in the same map, comma-separated: lemma1-e0, lemma1-e1, ellipsoid-e0,
    /// ellipsoid-e1.
    #[arg(long, value_delimiter = ',', value_parser = parse_kind)]
    pub also: Vec<(FrontierMethod, Embedding)>,
    /// Also the largest M_σ with an ellipsoid whose bound (--target-on) is at most this, on
    /// each embedding of the map.
    #[arg(long, allow_negative_numbers = true)]
    pub target: Option<f64>,
    /// What --target bounds: the norm or one component.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Norm)]
    pub target_on: ObjectiveArg,
    /// Write the map as CSV (m_v, then m_sigma_<kind>; empty where none).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write the map as SVG (a curve per kind, the paper's II–V points).
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Sharding of the map (--shard K/N --out FILE).
    #[command(flatten)]
    pub shard: ShardArgs,
}

fn parse_kind(s: &str) -> Result<(FrontierMethod, Embedding), String> {
    match s.trim() {
        "lemma1-e0" => Ok((FrontierMethod::Lemma1, Embedding::E0)),
        "lemma1-e1" => Ok((FrontierMethod::Lemma1, Embedding::E1)),
        "ellipsoid-e0" => Ok((FrontierMethod::Ellipsoid, Embedding::E0)),
        "ellipsoid-e1" => Ok((FrontierMethod::Ellipsoid, Embedding::E1)),
        other => Err(format!(
            "{other:?} is not a kind: lemma1-e0, lemma1-e1, ellipsoid-e0, ellipsoid-e1"
        )),
    }
}
