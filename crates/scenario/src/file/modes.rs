//! The run's modes as the file (and the command line) name them: where the load comes from,
//! which angle the controller sees, what plays the actuator, and the leg's segment masses.

use serde::{Deserialize, Serialize};

/// Where the actuator's load comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum LoadMode {
    /// The Rapier leg of `assets/leg.urdf`: joint angles and loads from its multibody dynamics.
    #[default]
    Multibody,
    /// The paper's mode: `J theta'' + c theta' + k theta = tau - Load` with its closed-form load
    /// and inertia functions (Eq. 26-31).
    ClosedForm,
}

/// Which angle the PID closes the loop on (the paper's switch).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Feedback {
    /// A: the true angle of the joint.
    Measured,
    /// B: the estimator's `Net_C(M_hat, P)`.
    #[default]
    Estimated,
}

/// What plays the actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum PlantKind {
    /// The paper: Net_A and Net_B are the plant.
    Nn,
    /// The calibrated physical surrogate is the plant; the nets only estimate.
    Bench,
}

impl PlantKind {
    /// The plant a run of this load mode gets when its file names none. On the leg it is the
    /// surrogate: the nets then only estimate, as on a real controller, and the run shows the
    /// estimator's error against a physical bag. In closed-form mode it is the nets, as in the
    /// paper's own simulation.
    pub fn for_load(load: LoadMode) -> PlantKind {
        match load {
            LoadMode::Multibody => PlantKind::Bench,
            LoadMode::ClosedForm => PlantKind::Nn,
        }
    }
}

/// Segment masses of the leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Segments {
    /// The URDF's masses (Winter's anthropometry for the shipped leg).
    #[default]
    Urdf,
    /// Segments at 1e-3 of the payload: the paper's massless-segment assumption.
    NearMassless,
}
