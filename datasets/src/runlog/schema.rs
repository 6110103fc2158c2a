//! JSON Schemas of the five streams, stored in the MCAP file so that
//! generic tools can decode the messages. They describe exactly what
//! [`crate::model`] serialises.

use serde_json::{json, Value};

use crate::float;
use crate::model::Stream;

/// Schema name (as stored in the MCAP schema record) of a stream's messages.
pub fn schema_name(stream: Stream) -> &'static str {
    match stream {
        Stream::Poses => "plumelab.Pose",
        Stream::Odor => "plumelab.OdorReading",
        Stream::Wind => "plumelab.WindReading",
        Stream::DeviceEvents => "plumelab.DeviceEvent",
        Stream::Behaviour => "plumelab.BehaviourChange",
    }
}

/// The JSON Schema of a stream's messages.
pub fn json_schema(stream: Stream) -> Value {
    let number = float::json_schema();
    let robot =
        json!({"type": "integer", "minimum": 0, "maximum": u32::MAX, "description": "robot id"});
    let t = json!({"oneOf": number["oneOf"], "description": "seconds since the run's start"});
    let (properties, required) = match stream {
        Stream::Poses => (
            json!({
                "t": t, "robot": robot,
                "x": {"oneOf": number["oneOf"], "description": "metres, arena frame"},
                "y": {"oneOf": number["oneOf"], "description": "metres, arena frame"},
                "heading": {"oneOf": number["oneOf"], "description": "radians counter-clockwise from +x"},
                "origin": {"enum": ["camera", "odometry", "simulation"]},
                "quality": {"oneOf": number["oneOf"], "description": "tracker quality in [0, 1]"},
            }),
            json!(["t", "robot", "x", "y", "heading", "origin"]),
        ),
        Stream::Odor => (
            json!({"t": t, "robot": robot, "value": {"oneOf": number["oneOf"], "description": "raw sensor value"}}),
            json!(["t", "robot", "value"]),
        ),
        Stream::Wind => (
            json!({
                "t": t, "robot": robot,
                "angle": {"oneOf": number["oneOf"], "description": "direction the wind comes from, radians counter-clockwise from the robot's forward axis"},
                "confidence": number,
                "raw": {"type": "array", "items": number, "minItems": 6, "maxItems": 6, "description": "thermistor values s_1..s_6"},
            }),
            json!(["t", "robot", "angle", "confidence"]),
        ),
        Stream::DeviceEvents => (
            json!({
                "t": t,
                "device": {"type": "string"},
                "direction": {"enum": ["in", "out"], "description": "in: received from the device; out: sent to it"},
                "sentence": {"type": "string", "description": "NMEA sentence as on the wire, without line ending"},
            }),
            json!(["t", "device", "direction", "sentence"]),
        ),
        Stream::Behaviour => (
            json!({
                "t": t, "robot": robot,
                "behaviour": {"type": "string", "description": "the behaviour entered (surge, cast, spiral, ...)"},
                "reason": {"type": "string", "description": "why the algorithm switched"},
            }),
            json!(["t", "robot", "behaviour", "reason"]),
        ),
    };
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": schema_name(stream),
        "type": "object",
        "properties": properties,
        "required": required,
    })
}
