//! The plots of `cssm temporal --plot`: each run's error frame by frame (how fast a history
//! converges with each xi sequence, and where it lags), and flicker against error per method,
//! history and xi.

use crate::plot::{Axis, Chart, Series, Style, PALETTE};
use crate::studies::temporal::{xi_label, History, TemporalRecord};

fn name(r: &TemporalRecord) -> String {
    let history = match r.history {
        History::None => "no history",
        History::Reproject => "reproject",
    };
    match xi_label(r).as_str() {
        "-" => format!("{} {history}", r.algo),
        xi => format!("{} {history} xi {xi}", r.algo),
    }
}

/// RMSE against the frame index, one line per record.
pub fn error_per_frame(records: &[TemporalRecord], note: &str) -> Chart {
    let series = records
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let style = match r.history {
                History::None => Style::Dashed,
                History::Reproject => Style::Line,
            };
            let points = r
                .frame_rmse
                .iter()
                .enumerate()
                .map(|(f, e)| ((f + 1) as f64, *e))
                .collect();
            Series::new(&name(r), PALETTE[k / 2 % PALETTE.len()], style, points)
        })
        .collect();
    Chart {
        title: "Error frame by frame: how a history converges".into(),
        note: note.into(),
        x: Axis::linear("frame"),
        y: Axis::linear("RMSE of the visibility against the frame's reference"),
        series,
    }
}

/// Flicker against RMSE, one labelled point per record.
pub fn flicker_against_error(records: &[TemporalRecord], note: &str) -> Chart {
    let mut dots = Series::new(
        "method, history, xi",
        PALETTE[0],
        Style::Points,
        records
            .iter()
            .map(|r| (r.rmse, r.flicker.max(1e-5)))
            .collect(),
    );
    dots.point_labels = records.iter().map(name).collect();
    Chart {
        title: "Flicker against error".into(),
        note: format!("{note}; flicker below 1e-5 drawn at 1e-5"),
        x: Axis::linear("RMSE, mean over frames"),
        y: Axis::log("flicker: mean change between frames net of the reference's"),
        series: vec![dots],
    }
}
