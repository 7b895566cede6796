//! The layout a recording opens with: the leg in 3D beside the paper's Fig. 9/10 panels and the
//! event log.

use rerun::blueprint::{
    Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial3DView, TextLogView,
    TimeSeriesView, Vertical,
};
use rerun::{RecordingStream, RecordingStreamResult};

/// Sends the blueprint, embedded in the recording.
pub fn send(rec: &RecordingStream, actuated: &[String]) -> RecordingStreamResult<()> {
    let panel = |title: &str, quantity: &str| -> ContainerLike {
        TimeSeriesView::new(title)
            .with_origin("plots")
            .with_contents(actuated.iter().map(|j| format!("plots/{j}/{quantity}/**")))
            .into()
    };
    let plots = Vertical::new([
        panel("Bending angle (deg): command, true, estimated", "angle"),
        panel("Air mass (g): true, estimated", "mass"),
        panel("Torque (N m): actuator, estimated, wearer, load", "torque"),
        panel("Gauge pressure (kPa)", "pressure"),
        panel("Flow (dm3/min): commanded, delivered", "flow"),
    ]);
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
