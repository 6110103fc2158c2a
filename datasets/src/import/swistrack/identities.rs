//! Robots for particles that carry no id.

use std::collections::BTreeMap;

use super::parser::Sample;

/// Robot ids for samples without them (the 2022 particles file), by
/// optimal assignment frame to frame: each track predicts its next position
/// at constant velocity, and detections go to tracks so that the summed
/// distance is least (Kuhn-Munkres), none farther than `gate`; a detection
/// left over starts a new robot, a track unseen for 10 frames ends. With
/// never more than one particle in a frame, it is all one robot.
pub(super) fn assign_identities(samples: &mut [Sample], gate: f64) {
    struct Track {
        id: u32,
        position: (f64, f64),
        velocity: (f64, f64),
        frame: u64,
    }
    const LOST_AFTER_FRAMES: u64 = 10;
    let mut by_frame: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (i, s) in samples.iter().enumerate() {
        by_frame.entry(s.frame.unwrap_or(0)).or_default().push(i);
    }
    if by_frame.values().all(|v| v.len() <= 1) {
        samples.iter_mut().for_each(|s| s.robot = 0);
        return;
    }
    let mut tracks: Vec<Track> = Vec::new();
    let mut next_id = 0;
    for (frame, members) in by_frame {
        tracks.retain(|t| frame - t.frame <= LOST_AFTER_FRAMES);
        let predicted: Vec<(f64, f64)> = tracks
            .iter()
            .map(|t| {
                let dt = (frame - t.frame) as f64;
                (
                    t.position.0 + t.velocity.0 * dt,
                    t.position.1 + t.velocity.1 * dt,
                )
            })
            .collect();
        let distance = |i: usize, k: usize| {
            let s = &samples[members[i]];
            (s.x - predicted[k].0).hypot(s.y - predicted[k].1)
        };
        let matched =
            crate::assignment::optimal_assignment(members.len(), tracks.len(), &distance, gate);
        for (i, &sample) in members.iter().enumerate() {
            let (x, y) = (samples[sample].x, samples[sample].y);
            let id = match matched[i] {
                Some(k) => {
                    let t = &mut tracks[k];
                    let dt = (frame - t.frame).max(1) as f64;
                    t.velocity = ((x - t.position.0) / dt, (y - t.position.1) / dt);
                    t.position = (x, y);
                    t.frame = frame;
                    t.id
                }
                None => {
                    tracks.push(Track {
                        id: next_id,
                        position: (x, y),
                        velocity: (0.0, 0.0),
                        frame,
                    });
                    next_id += 1;
                    next_id - 1
                }
            };
            samples[sample].robot = id;
        }
    }
}
