//! The layout a recording opens with: the leg in 3D beside the paper's Fig. 9/10 panels and the
//! event log.

use rerun::blueprint::{
    Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial3DView, TextLogView,
    TimeSeriesView, Vertical,
};
use rerun::{RecordingStream, RecordingStreamResult};
use softleg_scenario::series::{ACTUATOR_SERIES, Panel};

/// Sends the blueprint, embedded in the recording.
pub fn send(
    rec: &RecordingStream,
    actuated: &[String],
    conditions: bool,
) -> RecordingStreamResult<()> {
    // One view per panel of the declaration that has recorded quantities, titled with its unit
    // and what it shows.
    let mut views: Vec<ContainerLike> = Vec::new();
    for panel in Panel::ALL {
        let labels: Vec<&str> = ACTUATOR_SERIES
            .iter()
            .filter(|q| q.panel == panel && q.recorded.is_some())
            .map(|q| q.label)
            .collect();
        if labels.is_empty() {
            continue;
        }
        let title = format!(
            "{} ({}): {}",
            panel.title(),
            panel.unit(),
            labels.join(", ")
        );
        let key = panel.key();
        views.push(
            TimeSeriesView::new(title)
                .with_origin("plots")
                .with_contents(actuated.iter().map(|j| format!("plots/{j}/{key}/**")))
                .into(),
        );
    }
    if conditions {
        // The protocol's conditions, each joint's wearer torque (logged after the runs).
        views.push(
            TimeSeriesView::new("Wearer torque by condition (N m): no-exo, zero-torque, assist")
                .with_origin("conditions")
                .into(),
        );
    }
    let plots = Vertical::new(views);
    let left = Vertical::new([
        ContainerLike::from(Spatial3DView::new("Leg").with_origin("world")),
        TextLogView::new("Events").with_origin("events").into(),
    ])
    .with_row_shares([3.0, 1.0]);
    let root = Horizontal::new([ContainerLike::from(left), plots.into()]);
    Blueprint::new(root).send(
        rec,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )
}
