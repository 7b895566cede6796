//! Reading a recording back with Rerun's own decoder: what the tests (and a user checking a
//! file) need.

use std::collections::BTreeMap;
use std::io::BufReader;
use std::path::Path;

use rerun::StoreKind;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::external::re_sdk_types::blueprint::archetypes::{TimePanelBlueprint, ViewBlueprint};
use rerun::log::{Chunk, LogMsg};

use crate::{BoxError, RecordError};

/// The recording's data, decoded: every entity path, and each scalar series as
/// `(sim_time_s, value)` in time order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Contents {
    /// Entity path -> number of rows logged to it.
    pub entities: BTreeMap<String, usize>,
    /// Entity path -> scalar samples.
    pub scalars: BTreeMap<String, Vec<(f64, f64)>>,
    /// Text-log lines.
    pub text_log: Vec<String>,
    /// Each text-log line's level (`INFO`, `WARN`), in the same order.
    pub text_log_levels: Vec<String>,
    /// Each series' legend name and colour (RGB), by entity path, as styled.
    pub series_styles: BTreeMap<String, (String, [u8; 3])>,
    /// Whether a blueprint travelled with the recording.
    pub has_blueprint: bool,
    /// The timeline the (last) blueprint selects.
    pub blueprint_timeline: Option<String>,
    /// The display names of the blueprint's views (of every blueprint sent).
    pub view_names: std::collections::BTreeSet<String>,
}

/// Reads a blueprint chunk: the timeline its time panel selects, its views' names.
fn read_blueprint(chunk: &Chunk, contents: &mut Contents) {
    let timeline = TimePanelBlueprint::descriptor_timeline().component;
    for t in chunk.iter_slices::<String>(timeline) {
        if let Some(name) = t.first() {
            contents.blueprint_timeline = Some(name.to_string());
        }
    }
    let name = ViewBlueprint::descriptor_display_name().component;
    for n in chunk.iter_slices::<String>(name) {
        contents.view_names.extend(n.iter().map(|x| x.to_string()));
    }
}

/// Reads a chunk's series style and text-log levels.
fn read_styles(chunk: &Chunk, entity: &str, contents: &mut Contents) {
    let names = rerun::SeriesLines::descriptor_names().component;
    let colors = rerun::SeriesLines::descriptor_colors().component;
    let name = chunk
        .iter_slices::<String>(names)
        .find_map(|n| n.first().map(|x| x.to_string()));
    let color = chunk
        .iter_slices::<u32>(colors)
        .find_map(|c| c.first().copied());
    if let (Some(name), Some(rgba)) = (name, color) {
        let [r, g, b, _] = rgba.to_be_bytes();
        contents
            .series_styles
            .insert(entity.to_string(), (name, [r, g, b]));
    }
    let level = rerun::TextLog::descriptor_level().component;
    for l in chunk.iter_slices::<String>(level) {
        contents
            .text_log_levels
            .extend(l.iter().map(|x| x.to_string()));
    }
}

impl Contents {
    /// Decodes a file. A file cut short (a run killed midway) yields what was written before
    /// the cut; a file that is not an `.rrd` at all is an error.
    pub fn read(path: &Path) -> Result<Contents, RecordError> {
        let fail = |e: BoxError| RecordError::Decode {
            path: path.display().to_string(),
            source: e,
        };
        let file = std::fs::File::open(path).map_err(|e| RecordError::Io {
            path: path.display().to_string(),
            source: Box::new(e),
        })?;
        let mut contents = Contents::default();
        let scalar_component = rerun::Scalars::descriptor_scalars().component;
        let text_component = rerun::TextLog::descriptor_text().component;
        for msg in DecoderApp::decode_lazy(BufReader::new(file)) {
            let msg = match msg {
                Ok(msg) => msg,
                // A cut-off tail: keep what came before it.
                Err(_) if !contents.entities.is_empty() => break,
                Err(e) => return Err(fail(Box::new(e))),
            };
            let LogMsg::ArrowMsg(store, arrow) = msg else {
                continue;
            };
            let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| fail(Box::new(e)))?;
            if store.kind() == StoreKind::Blueprint {
                contents.has_blueprint = true;
                read_blueprint(&chunk, &mut contents);
                continue;
            }
            let entity = chunk.entity_path().to_string();
            let entity = entity.trim_start_matches('/').to_string();
            *contents.entities.entry(entity.clone()).or_default() += chunk.num_rows();
            let times: Option<Vec<f64>> = chunk
                .timelines()
                .get(&"sim_time".into())
                .map(|t| t.times_raw().iter().map(|ns| *ns as f64 * 1e-9).collect());
            let values: Vec<f64> = chunk
                .iter_slices::<f64>(scalar_component)
                .filter_map(|s| s.first().copied())
                .collect();
            if let (Some(times), false) = (&times, values.is_empty()) {
                contents
                    .scalars
                    .entry(entity.clone())
                    .or_default()
                    .extend(times.iter().copied().zip(values));
            }
            read_styles(&chunk, &entity, &mut contents);
            for text in chunk.iter_slices::<String>(text_component) {
                contents.text_log.extend(text.iter().map(|t| t.to_string()));
            }
        }
        for series in contents.scalars.values_mut() {
            series.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        Ok(contents)
    }
}
