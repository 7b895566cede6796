//! The layout a recording opens with, written as Rerun's blueprint archetypes: the leg in 3D and
//! the event log on the left; on the right, in tabs, a column per actuated joint with its
//! angle, torque and pressure (first tab) or its air mass and flow (second), and (when the
//! protocol ran more than one condition) the wearer's torque by condition, a plot per joint.
//!
//! The SDK's builders (`rerun::blueprint::TimeSeriesView`, ...) cannot set a view's properties
//! (legend corner, background, camera, log columns) from Rust in 0.36, and they draw random ids,
//! so the same run would give a different file. This module logs the same archetypes the
//! builders do, with ids drawn from the recording's layout (the same layout, the same ids) and
//! with the properties set.

use std::collections::BTreeMap;

use rerun::blueprint::components::{
    BackgroundKind, ContainerKind, Corner2D, IncludedContent, PanelState, PlayState,
    QueryExpression, RootContainer, RowShare, TimelineName, ViewClass,
};
use rerun::blueprint::datatypes::{TextLogColumn, TextLogColumnKind, TimelineColumn};
use rerun::external::re_log_types::BlueprintActivationCommand;
use rerun::external::re_sdk_types::blueprint::archetypes::{
    Background, ContainerBlueprint, EyeControls3D, PanelBlueprint, PlotLegend, ScalarAxis,
    TextLogColumns, TimePanelBlueprint, ViewBlueprint, ViewContents, ViewportBlueprint,
};
use rerun::log::LogMsg;
use rerun::{AsComponents, RecordingStream, RecordingStreamBuilder, RecordingStreamResult};
use softleg_scenario::series::{ACTUATOR_SERIES, Panel};

/// The timeline the recording opens on: simulated time, in seconds.
pub const TIMELINE: &str = "sim_time";

/// Where a view or a container is in the blueprint, and its id.
struct Node {
    path: String,
    id: [u8; 16],
}

/// Logs blueprint archetypes with ids numbered in the order of creation (a fixed prefix, then
/// the count), so the same layout always has the same ids.
struct Writer {
    stream: RecordingStream,
    count: u64,
}

fn uuid_text(b: &[u8; 16]) -> String {
    let h: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!(
        "{}-{}-{}-{}-{}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    )
}

impl Writer {
    fn next_id(&mut self) -> [u8; 16] {
        self.count += 1;
        // A UUID-shaped id: "sfl1" marks softleg's blueprints, the count makes it unique.
        let mut id = [0u8; 16];
        id[..4].copy_from_slice(b"sfl1");
        id[6] = 0x40;
        id[8] = 0x80;
        id[8..16].copy_from_slice(&(self.count | 0x8000_0000_0000_0000).to_be_bytes());
        id
    }

    /// A view of `class` (`TimeSeries`, `3D`, `TextLog`) showing `contents` from `origin`,
    /// with its properties (archetype name, value).
    fn view(
        &mut self,
        class: &str,
        name: &str,
        origin: &str,
        contents: &[String],
        properties: &[(&str, &dyn AsComponents)],
    ) -> RecordingStreamResult<Node> {
        let id = self.next_id();
        let path = format!("view/{}", uuid_text(&id));
        self.stream.log(
            format!("{path}/ViewContents"),
            &ViewContents::new(contents.iter().map(|q| QueryExpression(q.clone().into()))),
        )?;
        self.stream.log(
            path.as_str(),
            &ViewBlueprint::new(ViewClass(class.into()))
                .with_display_name(name)
                .with_space_origin(origin),
        )?;
        for (property, value) in properties {
            self.stream.log(format!("{path}/{property}"), *value)?;
        }
        Ok(Node { path, id })
    }

    /// A container of `kind` holding `children`, with row shares (for a vertical one) or
    /// column shares (for a horizontal one), and a grid's column count.
    fn container(
        &mut self,
        kind: ContainerKind,
        name: &str,
        children: &[Node],
        shares: &[f32],
        grid_columns: Option<u32>,
    ) -> RecordingStreamResult<Node> {
        let id = self.next_id();
        let path = format!("container/{}", uuid_text(&id));
        let mut arch = ContainerBlueprint::new(kind)
            .with_display_name(name)
            .with_contents(
                children
                    .iter()
                    .map(|c| IncludedContent(c.path.clone().into())),
            );
        if !shares.is_empty() {
            arch = match kind {
                ContainerKind::Horizontal => arch.with_col_shares(shares.iter().copied()),
                _ => arch.with_row_shares(shares.iter().map(|&s| RowShare(s.into()))),
            };
        }
        if let Some(n) = grid_columns {
            arch = arch.with_grid_columns(n);
        }
        self.stream.log(path.as_str(), &arch)?;
        Ok(Node { path, id })
    }
}

/// The part of a plot's height above its data kept free for the legend, per legend line: the
/// legend sits in the top right corner, over no curve.
const LEGEND_ROOM_PER_LINE: f64 = 0.09;

/// A plot's y range: the data's, with room above it for a legend of `lines` lines.
fn with_room(range: [f64; 2], lines: usize) -> [f64; 2] {
    let [lo, hi] = range;
    let span = (hi - lo).max(1e-6);
    let room = LEGEND_ROOM_PER_LINE * lines as f64;
    // The data keep (1 - room) of the height.
    [lo - 0.03 * span, hi + span * room / (1.0 - room).max(0.2)]
}

/// A time-series view's properties: its legend in the top right corner and, once the data's
/// range is known, a y range with room for it.
fn plot_properties(range: Option<[f64; 2]>, lines: usize) -> (PlotLegend, Option<ScalarAxis>) {
    let legend = PlotLegend::new().with_corner(Corner2D::RightTop);
    let axis = range.map(|r| ScalarAxis::new().with_range(with_room(r, lines)));
    (legend, axis)
}

/// The first tab's panels: what the joint does and what the bag gives; the second's: the air.
const MOTION_PANELS: [Panel; 3] = [Panel::Angle, Panel::Torque, Panel::Pressure];
const AIR_PANELS: [Panel; 3] = [Panel::Mass, Panel::Flow, Panel::DeadTime];

/// The joints' plots of `panels`: a column per actuated joint, a plot per panel with recorded
/// quantities.
fn actuator_plots(
    w: &mut Writer,
    name: &str,
    panels: &[Panel],
    actuated: &[String],
    ranges: &BTreeMap<String, [f64; 2]>,
) -> RecordingStreamResult<Node> {
    let mut columns = Vec::new();
    for joint in actuated {
        let mut plots = Vec::new();
        for &panel in panels {
            let lines = ACTUATOR_SERIES
                .iter()
                .filter(|q| q.panel == panel && q.recorded.is_some())
                .count();
            if lines == 0 {
                continue;
            }
            let key = format!("{joint}/{}", panel.key());
            let (legend, axis) = plot_properties(ranges.get(&key).copied(), lines);
            let mut properties: Vec<(&str, &dyn AsComponents)> = vec![("PlotLegend", &legend)];
            if let Some(axis) = &axis {
                properties.push(("ScalarAxis", axis));
            }
            plots.push(w.view(
                "TimeSeries",
                &format!("{joint}: {} ({})", panel.title(), panel.unit()),
                &format!("plots/{joint}"),
                &[format!("plots/{key}/**")],
                &properties,
            )?);
        }
        columns.push(w.container(ContainerKind::Vertical, joint, &plots, &[], None)?);
    }
    w.container(ContainerKind::Horizontal, name, &columns, &[], None)
}

/// The wearer's torque by condition, a plot per joint.
fn condition_plots(
    w: &mut Writer,
    compared: &Compared,
    ranges: &BTreeMap<String, [f64; 2]>,
) -> RecordingStreamResult<Node> {
    let (joints, conditions) = (&compared.joints, &compared.conditions);
    let mut plots = Vec::new();
    for joint in joints {
        let (legend, axis) =
            plot_properties(ranges.get(&format!("conditions/{joint}")).copied(), 3);
        let mut properties: Vec<(&str, &dyn AsComponents)> = vec![("PlotLegend", &legend)];
        if let Some(axis) = &axis {
            properties.push(("ScalarAxis", axis));
        }
        plots.push(
            w.view(
                "TimeSeries",
                &format!("{joint}: wearer torque by condition (N m)"),
                "conditions",
                &conditions
                    .iter()
                    .map(|key| format!("conditions/{key}/{joint}/**"))
                    .collect::<Vec<_>>(),
                &properties,
            )?,
        );
    }
    w.container(
        ContainerKind::Vertical,
        "wearer torque by condition",
        &plots,
        &[],
        None,
    )
}

/// The learning curves: per joint, the tracking error and the peak extension moment of each
/// trial, a bar per trial, a view per condition practised (bar charts in one view are drawn over
/// one another and their colours blend).
fn learning_plots(w: &mut Writer, compared: &Compared) -> RecordingStreamResult<Node> {
    // Assist-naive is the assisted practice's first trial: it has no curve of its own.
    let practised: Vec<&String> = compared
        .conditions
        .iter()
        .filter(|c| c.as_str() != "assist_naive")
        .collect();
    let mut columns = Vec::new();
    for joint in &compared.joints {
        let mut plots = Vec::new();
        for (what, title) in [
            ("tracking", "RMS tracking error by trial (deg)"),
            ("peak_extension", "peak extension moment by trial (N m)"),
        ] {
            for key in &practised {
                plots.push(w.view(
                    "BarChart",
                    &format!("{joint}, {}: {title}", key.replace('_', "-")),
                    "learning",
                    &[format!("learning/{joint}/{what}/{key}")],
                    &[],
                )?);
            }
        }
        columns.push(w.container(ContainerKind::Vertical, joint, &plots, &[], None)?);
    }
    w.container(
        ContainerKind::Horizontal,
        "learning curves",
        &columns,
        &[],
        None,
    )
}

/// The leg in 3D, seen from the side (the leg moves in the x-z plane), framing it standing and
/// squatting: the eye 2.3 m off the sagittal plane at mid-height.
fn leg_view(w: &mut Writer) -> RecordingStreamResult<Node> {
    let background = Background::new(BackgroundKind::SolidColor).with_color([40, 42, 48]);
    let eye = EyeControls3D::new()
        .with_position([0.15, -2.3, 0.85])
        .with_look_target([0.15, 0.0, 0.85])
        .with_eye_up([0.0, 0.0, 1.0]);
    w.view(
        "3D",
        "leg (side view)",
        "world",
        &["world/**".to_string()],
        &[("Background", &background), ("EyeControls3D", &eye)],
    )
}

/// The event log: simulated time, level and text (every event is on one entity).
fn events_view(w: &mut Writer) -> RecordingStreamResult<Node> {
    let columns = TextLogColumns::new()
        .with_timeline_columns([TimelineColumn {
            visible: true.into(),
            timeline: TIMELINE.into(),
        }])
        .with_text_log_columns([
            TextLogColumn {
                visible: false.into(),
                kind: TextLogColumnKind::EntityPath,
            },
            TextLogColumn {
                visible: true.into(),
                kind: TextLogColumnKind::LogLevel,
            },
            TextLogColumn {
                visible: true.into(),
                kind: TextLogColumnKind::Body,
            },
        ]);
    w.view(
        "TextLog",
        "events",
        "events",
        &["events/**".to_string()],
        &[("TextLogColumns", &columns)],
    )
}

/// What the protocol's tab compares: the wearer's torque at each joint, under each condition.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Compared {
    /// The joints (every joint the wearer drives).
    pub joints: Vec<String>,
    /// The conditions' keys (`no_exo`, `zero_torque`, `assist_naive`, `assist`).
    pub conditions: Vec<String>,
    /// Whether the person practised before the recorded trials (a tab shows the learning
    /// curves).
    pub practised: bool,
}

/// Sends the blueprint, embedded in the recording: `actuated` joints get plots; when
/// `compared` has joints (the protocol ran more than one condition) a tab compares the
/// wearer's torque by condition. `ranges` are the data's y ranges by view (`knee/torque`,
/// `conditions/knee`), known once the run is over: the run sends the blueprint at its start
/// without them and again at its end with them, and the second replaces the first.
pub fn send(
    rec: &RecordingStream,
    actuated: &[String],
    compared: &Compared,
    ranges: &BTreeMap<String, [f64; 2]>,
) -> RecordingStreamResult<()> {
    let application = rec
        .store_info()
        .map_or_else(|| "softleg".into(), |i| i.application_id().clone());
    let (stream, storage) = RecordingStreamBuilder::new(application)
        .recording_id("softleg-blueprint")
        .blueprint()
        .memory()?;
    stream.set_time_sequence("blueprint", 0);
    let mut w = Writer { stream, count: 0 };
    let leg = leg_view(&mut w)?;
    let events = events_view(&mut w)?;
    let left = w.container(
        ContainerKind::Vertical,
        "leg and events",
        &[leg, events],
        &[2.0, 1.0],
        None,
    )?;
    let mut tabs = vec![
        actuator_plots(
            &mut w,
            "angle, torque, pressure",
            &MOTION_PANELS,
            actuated,
            ranges,
        )?,
        actuator_plots(&mut w, "air mass and flow", &AIR_PANELS, actuated, ranges)?,
    ];
    if !compared.joints.is_empty() {
        tabs.push(condition_plots(&mut w, compared, ranges)?);
        if compared.practised {
            tabs.push(learning_plots(&mut w, compared)?);
        }
    }
    let right = w.container(ContainerKind::Tabs, "plots", &tabs, &[], None)?;
    let root = w.container(
        ContainerKind::Horizontal,
        "softleg",
        &[left, right],
        &[2.0, 3.0],
        None,
    )?;
    w.stream.log(
        "viewport",
        &ViewportBlueprint::new()
            .with_root_container(RootContainer(rerun::datatypes::Uuid { bytes: root.id }))
            .with_auto_layout(false)
            .with_auto_views(false),
    )?;
    // The side panels folded away, so the plots get the height; the time panel keeps its
    // play bar and timeline.
    w.stream.log(
        "time_panel",
        &TimePanelBlueprint::new()
            .with_timeline(TimelineName(TIMELINE.into()))
            .with_play_state(PlayState::Paused)
            .with_state(PanelState::Collapsed),
    )?;
    for panel in ["blueprint_panel", "selection_panel"] {
        w.stream.log(
            panel,
            &PanelBlueprint::new().with_state(PanelState::Collapsed),
        )?;
    }
    // A memory sink holds what was logged; taking it flushes the batcher first.
    let msgs: Vec<LogMsg> = storage.take();
    let Some(blueprint_id) = msgs.iter().find_map(|m| match m {
        LogMsg::SetStoreInfo(info) => Some(info.info.store_id.clone()),
        _ => None,
    }) else {
        return Ok(());
    };
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}
