//! Any bytes as SwisTrack's live NMEA stream (`NmeaStepReader`, what the
//! tracker reads from a `swistrack://` camera): never a panic, and the
//! same steps whether the bytes arrive at once or in pieces (the count of
//! lines not read may differ: an over-long line cut by a `$` is noticed
//! only when its piece is).
#![no_main]

use datasets::import::{NmeaLayout, NmeaStep, NmeaStepReader};
use libfuzzer_sys::fuzz_target;

fn steps(reader: &mut NmeaStepReader) -> Vec<NmeaStep> {
    std::iter::from_fn(|| reader.next_step()).collect()
}

fuzz_target!(|data: &[u8]| {
    let Some((&cut, data)) = data.split_first() else {
        return;
    };
    for layout in [NmeaLayout::Auto, NmeaLayout::Current, NmeaLayout::Old] {
        let mut whole = NmeaStepReader::new(layout);
        whole.push(data);
        let at_once = steps(&mut whole);
        let mut pieces = NmeaStepReader::new(layout);
        for chunk in data.chunks(usize::from(cut).max(1)) {
            pieces.push(chunk);
        }
        // NaN fields compare unequal: compare what was read, as text.
        assert_eq!(format!("{at_once:?}"), format!("{:?}", steps(&mut pieces)));
    }
});
