//! Reading a recording back: the values its entities hold step by step, decoded from an
//! `.rrd` file by the SDK's own decoder (the version that writes vengine's recordings), so
//! that a test, or a script of the user's, can check or take out what the viewer will show.

use crate::error::RecordError;
use crate::rerun::components::LineStrip3D;
use crate::rerun::components::{RotationAxisAngle, Scalar, Translation3D};
use crate::rerun::log::{Chunk, LogMsg};
use crate::rerun::LineStrips3D;
use crate::rerun::{Scalars, StoreKind, TimelineName, Transform3D};
use re_log_encoding::DecoderApp;
use std::collections::BTreeMap;
use std::path::Path;

/// One value an entity holds at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<T> {
    /// The step's engine angle (whole degrees, the `crank_angle` timeline).
    pub crank_angle: i64,
    /// The step's time (ns, the `time` timeline).
    pub time_ns: i64,
    /// The value.
    pub value: T,
}

/// An entity's static values: those vengine checks a drawing by (the placing of each
/// cylinder's frame, the lines of its bore, axis and offset).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StaticValues {
    /// Its `Transform3D` translation (m), where it has one.
    pub translation: Option<[f64; 3]>,
    /// Its `Transform3D` rotation about +z (rad, counter-clockwise positive), where it has
    /// one.
    pub rotation: Option<f64>,
    /// Its `LineStrips3D` strips, each its points (m).
    pub line_strips: Vec<Vec<[f64; 3]>>,
}

/// The temporal values of a recording by entity path (without the leading `/`), each
/// entity's samples in the order of their time (those at one time in the order logged):
/// its scalars (`plots/…`, `errors/…`), and its bodies' transforms (`engine/…`), a
/// translation (m) and a rotation about +z (rad, counter-clockwise positive as Rerun's; the
/// drawing turns a clockwise-positive angle a by −a); and the paths that hold static data
/// (the drawn bodies, the curves' names) with some of it. The blueprint is left out, as are
/// the values of steps logged without both timelines.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordedValues {
    /// Each entity's `Scalars` (one a step).
    pub scalars: BTreeMap<String, Vec<Sample<f64>>>,
    /// Each body's `Transform3D` translation (x, y, z; m).
    pub translations: BTreeMap<String, Vec<Sample<[f64; 3]>>>,
    /// Each body's `Transform3D` rotation about +z (rad).
    pub rotations: BTreeMap<String, Vec<Sample<f64>>>,
    /// The entities with static data, with its transform and line strips.
    pub statics: BTreeMap<String, StaticValues>,
}

/// The value logged at a step of `(crank_angle, time_ns)`.
fn sample<T>((crank_angle, time_ns): (i64, i64), value: T) -> Sample<T> {
    Sample {
        crank_angle,
        time_ns,
        value,
    }
}

impl RecordedValues {
    /// Reads the recording in the `.rrd` file at `path`.
    ///
    /// Errors where the file cannot be read or decoded, where a row (a step, or an entity's
    /// static data) holds more than one scalar, translation or rotation, and where a
    /// rotation is not about +z (vengine draws in planes across the crankshaft).
    pub fn read(path: &Path) -> Result<Self, RecordError> {
        let failed = |reason: String| RecordError::Read {
            path: path.display().to_string(),
            reason,
        };
        let file = std::fs::File::open(path).map_err(|e| failed(e.to_string()))?;
        let mut r = RecordedValues::default();
        let (crank, time) = (
            TimelineName::from_static_str("crank_angle"),
            TimelineName::from_static_str("time"),
        );
        for msg in DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
            let msg = msg.map_err(|e| failed(format!("not a readable recording: {e}")))?;
            let LogMsg::ArrowMsg(store, arrow) = msg else {
                continue;
            };
            if store.kind() != StoreKind::Recording {
                continue;
            }
            let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| failed(e.to_string()))?;
            let entity = chunk.entity_path().to_string();
            let entity = entity.trim_start_matches('/').to_string();
            let steps = |id| {
                chunk
                    .iter_component_indices(crank, id)
                    .zip(chunk.iter_component_indices(time, id))
                    .map(|((a, _), (t, _))| (a.as_i64(), t.as_i64()))
                    .collect::<Vec<_>>()
            };
            // a rotation's angle about +z (rad)
            let about_z = |rotation: crate::rerun::datatypes::RotationAxisAngle| {
                if rotation.axis.0 == [0.0, 0.0, 1.0] {
                    Ok(f64::from(rotation.angle.radians))
                } else {
                    Err(failed(format!(
                        "{entity}: a rotation about {:?}, not +z",
                        rotation.axis.0
                    )))
                }
            };
            let one = |len: usize, what: &str| {
                if len == 1 {
                    Ok(())
                } else {
                    Err(failed(format!("{entity}: {len} {what} in one row")))
                }
            };
            if chunk.is_static() {
                let values = r.statics.entry(entity.clone()).or_default();
                let id = Transform3D::descriptor_translation().component;
                for v in chunk.iter_component::<Translation3D>(id) {
                    one(v.len(), "translations")?;
                    values.translation = Some(v[0].0 .0.map(f64::from));
                }
                let id = Transform3D::descriptor_rotation_axis_angle().component;
                for v in chunk.iter_component::<RotationAxisAngle>(id) {
                    one(v.len(), "rotations")?;
                    values.rotation = Some(about_z(v[0].0)?);
                }
                let id = LineStrips3D::descriptor_strips().component;
                for v in chunk.iter_component::<LineStrip3D>(id) {
                    values.line_strips = v
                        .iter()
                        .map(|strip| strip.0.iter().map(|p| p.0.map(f64::from)).collect())
                        .collect();
                }
                continue;
            }
            let id = Scalars::descriptor_scalars().component;
            for (at, v) in steps(id)
                .into_iter()
                .zip(chunk.iter_component::<Scalar>(id))
            {
                one(v.len(), "scalars")?;
                let s = sample(at, v[0].0 .0);
                r.scalars.entry(entity.clone()).or_default().push(s);
            }
            let id = Transform3D::descriptor_translation().component;
            for (at, v) in steps(id)
                .into_iter()
                .zip(chunk.iter_component::<Translation3D>(id))
            {
                one(v.len(), "translations")?;
                let s = sample(at, v[0].0 .0.map(f64::from));
                r.translations.entry(entity.clone()).or_default().push(s);
            }
            let id = Transform3D::descriptor_rotation_axis_angle().component;
            for (at, v) in steps(id)
                .into_iter()
                .zip(chunk.iter_component::<RotationAxisAngle>(id))
            {
                one(v.len(), "rotations")?;
                let s = sample(at, about_z(v[0].0)?);
                r.rotations.entry(entity.clone()).or_default().push(s);
            }
        }
        for samples in r.scalars.values_mut().chain(r.rotations.values_mut()) {
            samples.sort_by_key(|s| s.time_ns);
        }
        for samples in r.translations.values_mut() {
            samples.sort_by_key(|s| s.time_ns);
        }
        Ok(r)
    }

    /// The values of the scalar entity `entity`, in the order of their time (`None` where the
    /// recording has none).
    pub fn scalar(&self, entity: &str) -> Option<Vec<f64>> {
        self.scalars
            .get(entity)
            .map(|s| s.iter().map(|s| s.value).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file that is missing, or not a recording, or a recording cut short, is refused
    /// naming the file, never read as an empty recording.
    #[test]
    fn what_is_not_a_recording_is_refused_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("vengine-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let missing = dir.join("missing.rrd");
        let text = dir.join("text.rrd");
        std::fs::write(&text, "theta_deg,total_nm\n0,1\n").unwrap();
        for path in [&missing, &text] {
            match RecordedValues::read(path) {
                Err(RecordError::Read { path: named, .. }) => {
                    assert_eq!(named, path.display().to_string())
                }
                other => panic!("{}: {other:?}", path.display()),
            }
        }
        // a recording cut in half (a run stopped mid-write): what it holds up to the cut, or a
        // refusal naming the file, not a panic
        let (rec, storage) = crate::rerun::RecordingStreamBuilder::new("vengine-test")
            .memory()
            .unwrap();
        let scene = crate::drawing::tests::scene(0.0, 0.0, 0.13);
        let options = crate::AnimationOptions {
            rpm: 3000.0,
            revolutions: 0.1,
            step_deg: 1,
        };
        crate::animate(&rec, &scene, &options).unwrap();
        let bytes = storage.drain_as_bytes().unwrap();
        let whole = dir.join("whole.rrd");
        std::fs::write(&whole, &bytes).unwrap();
        let read = RecordedValues::read(&whole).unwrap();
        assert_eq!(
            read.scalar("plots/inertia_torque_nm/total").unwrap().len(),
            37
        );
        let cut = dir.join("cut.rrd");
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        match RecordedValues::read(&cut) {
            Ok(part) => {
                let total = part
                    .scalar("plots/inertia_torque_nm/total")
                    .unwrap_or_default();
                assert!(
                    total.len() <= 37,
                    "{} steps from half the file",
                    total.len()
                );
            }
            Err(RecordError::Read { path, .. }) => assert_eq!(path, cut.display().to_string()),
            Err(other) => panic!("{other:?}"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
