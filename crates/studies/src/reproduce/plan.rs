//! What a reproduction runs: the wall models, the fidelity and the sizes of every stage ([`Plan`], `plan.json`).

use super::*;

/// The three viscosities of the paper, Pa·s.
pub const VISCOSITIES: [f64; 3] = peristalsis_core::paper::VISCOSITIES;

/// Which wall a reproduction runs (`--model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WallModel {
    /// The paper's model: `lammps-compatible`, its soft contact and springs as the paper has
    /// them; its leaks are measured and reported, never a stop.
    Paper,
    /// The sealed wall (`[sealed]`: surface contact, the crossing guard, rings
    /// that reopen; docs/sealed-wall.md).
    Sealed,
}

impl WallModel {
    /// Both, in the order they run.
    pub const ALL: [WallModel; 2] = [WallModel::Paper, WallModel::Sealed];

    /// The name on the command line and of its folder.
    pub fn name(self) -> &'static str {
        match self {
            WallModel::Paper => "paper",
            WallModel::Sealed => "sealed",
        }
    }

    /// Its name in tables and figure titles.
    pub fn title(self) -> &'static str {
        match self {
            WallModel::Paper => "paper's model",
            WallModel::Sealed => "sealed wall",
        }
    }

    /// The suffix of its presets (`training-fast-sealed`; the paper's have none).
    pub fn preset_suffix(self) -> &'static str {
        match self {
            WallModel::Paper => "",
            WallModel::Sealed => "-sealed",
        }
    }
}

impl fmt::Display for WallModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `--model`: one wall model or both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelSelection {
    /// One model.
    One(WallModel),
    /// Both, side by side (the default).
    Both,
}

impl ModelSelection {
    /// The spellings on the command line.
    pub const NAMES: [&'static str; 3] = ["paper", "sealed", "both"];

    /// The models it runs, in order.
    pub fn models(self) -> Vec<WallModel> {
        match self {
            ModelSelection::One(m) => vec![m],
            ModelSelection::Both => WallModel::ALL.to_vec(),
        }
    }
}

impl FromStr for ModelSelection {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "paper" => Ok(ModelSelection::One(WallModel::Paper)),
            "sealed" => Ok(ModelSelection::One(WallModel::Sealed)),
            "both" => Ok(ModelSelection::Both),
            _ => Err(format!("unknown model `{s}`; valid: paper, sealed, both")),
        }
    }
}

/// Which scenes the stages run on (`--fidelity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fidelity {
    /// `fast` (the default): the sweep, the training and the inflamed runs on the 2D channel
    /// (`*-fast` presets), the final evaluation (stage 3) on the paper's scene. The
    /// speed-accuracy study qualifies no cheap scene of the paper's wall at all three
    /// viscosities, and the one it qualifies for the sealed wall (`lumen-3d-sealed`) costs
    /// nearly as much as the paper scene per simulated second, which buys nothing inside the
    /// budget (docs/decisions.md, "reproduce v2", has the costs).
    Fast,
    /// `paper`: every stage on the paper's 3D scene at the paper's budget (days).
    Paper,
}

impl Fidelity {
    /// Every fidelity, in `--help` order.
    pub const ALL: [Fidelity; 2] = [Fidelity::Fast, Fidelity::Paper];

    /// The name on the command line and in `plan.json`.
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::Fast => "fast",
            Fidelity::Paper => "paper",
        }
    }

    /// The suffix of the presets of the stages that may run on a cheap scene (sweep,
    /// training, inflamed): `-fast` for the channel, none for the paper's scene.
    pub fn preset_suffix(self) -> &'static str {
        match self {
            Fidelity::Fast => "-fast",
            Fidelity::Paper => "",
        }
    }
}

impl fmt::Display for Fidelity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Fidelity {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Fidelity::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| format!("unknown fidelity `{s}`; valid: fast, paper"))
    }
}

/// Which scene a stage runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scene {
    /// The fidelity's scene for the sweep, the training and the inflamed runs.
    Stages,
    /// The paper's scene: the final evaluation.
    Evaluation,
}

/// Sizes of every stage (`plan.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The scenes.
    pub fidelity: Fidelity,
    /// A smoke run of every stage (numbers not meaningful).
    pub quick: bool,
    /// The wall models, in the order they run.
    #[serde(default = "both_models")]
    pub models: Vec<WallModel>,
    /// Fixed wave speeds of the sweep, m/s.
    pub sweep_speeds: Vec<f64>,
    /// Simulated seconds of each sweep point.
    pub sweep_duration: f64,
    /// Seeds of the stretch-sensing training runs.
    pub train_seeds: Vec<u64>,
    /// CEM iterations per training run.
    pub train_iterations: usize,
    /// Episodes per iteration.
    pub train_episodes: usize,
    /// Simulated seconds of a training episode.
    pub episode_duration: f64,
    /// Wave speed at the start of a training episode, m/s (a number, or drawn uniformly).
    #[serde(default)]
    pub train_initial_speed: InitialSpeed,
    /// Simulated seconds of a healthy (evaluation) run.
    pub run_duration: f64,
    /// Wave speed at the start of an adaptive or omniscient evaluation run, m/s (`None`: from
    /// rest, the paper's protocol).
    #[serde(default)]
    pub run_initial_speed: Option<f64>,
    /// Settling time of the evaluation runs, s (`None`: the preset's).
    #[serde(default)]
    pub evaluation_settle: Option<f64>,
    /// Onset of the inflammation, s.
    pub inflamed_onset: f64,
    /// Simulated seconds of an inflamed run.
    pub inflamed_duration: f64,
}

pub(super) fn both_models() -> Vec<WallModel> {
    WallModel::ALL.to_vec()
}

impl Plan {
    /// The plan of a fidelity, full or `quick` (≤ 2 minutes), for both models.
    ///
    /// `fast` is sized from measured costs to fit 15 minutes on a 2-core machine: the final
    /// evaluation on the paper scene is most of the time, the channel's stages a small part
    /// (the costs: docs/performance.md, "`reproduce`"; docs/decisions.md, "Plan sizes of
    /// `fast` come from measured costs").
    pub fn new(fidelity: Fidelity, quick: bool) -> Self {
        if quick {
            return Plan {
                fidelity,
                quick,
                models: both_models(),
                sweep_speeds: vec![0.03, 0.05, 0.08],
                sweep_duration: 1.0,
                train_seeds: vec![1],
                train_iterations: 2,
                train_episodes: 4,
                episode_duration: 0.5,
                train_initial_speed: InitialSpeed::Uniform { min: 0.0, max: 0.1 },
                run_duration: 0.3,
                run_initial_speed: Some(0.05),
                evaluation_settle: Some(0.1),
                inflamed_onset: 0.3,
                inflamed_duration: 0.8,
            };
        }
        match fidelity {
            Fidelity::Fast => Plan {
                fidelity,
                quick,
                models: both_models(),
                sweep_speeds: (1..=10).map(|k| k as f64 * 0.01).collect(),
                sweep_duration: 5.0,
                train_seeds: vec![1, 2],
                train_iterations: 9,
                train_episodes: 10,
                episode_duration: 5.0,
                // Random starts: from rest an episode cannot pass Δv·duration/interval
                // (5 cm/s), below the channel's v* (docs/learning.md).
                train_initial_speed: InitialSpeed::Uniform { min: 0.0, max: 0.1 },
                run_duration: 5.0,
                // The midpoint of the speed range [0, 10] cm/s the policy was trained over.
                run_initial_speed: Some(0.05),
                evaluation_settle: None,
                inflamed_onset: 5.0,
                inflamed_duration: 15.0,
            },
            Fidelity::Paper => Plan {
                fidelity,
                quick,
                models: both_models(),
                sweep_speeds: (1..=10).map(|k| k as f64 * 0.01).collect(),
                sweep_duration: 10.0,
                train_seeds: vec![1, 2],
                train_iterations: 200,
                train_episodes: 10,
                episode_duration: 5.0,
                // The paper's protocol: from rest.
                train_initial_speed: InitialSpeed::Fixed(0.0),
                run_duration: 10.0,
                run_initial_speed: None,
                evaluation_settle: None,
                inflamed_onset: 10.0,
                inflamed_duration: 30.0,
            },
        }
    }

    /// The preset suffix of a stage's scene.
    pub(crate) fn suffix(&self, scene: Scene) -> &'static str {
        match scene {
            Scene::Stages => self.fidelity.preset_suffix(),
            Scene::Evaluation => "",
        }
    }

    /// The sweep preset of `model`.
    pub(crate) fn sweep_preset(&self, model: WallModel) -> String {
        format!("fixed-wave-sweep{}{}", self.suffix(Scene::Stages), model.preset_suffix())
    }

    /// The episode preset of `model` on `scene` (training, evaluation, inflamed runs).
    pub(crate) fn episode_preset(&self, model: WallModel, scene: Scene) -> String {
        format!("training{}{}", self.suffix(scene), model.preset_suffix())
    }
}
