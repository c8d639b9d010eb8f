//! Stacked time plots written as PNG into `docs/` (text only where the DejaVu font is
//! installed; the bitmap backend needs no fontconfig).

use plotters::prelude::*;
use std::sync::OnceLock;

fn have_text() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| {
        match std::fs::read("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf") {
            Ok(bytes) => plotters::style::register_font(
                "sans-serif",
                FontStyle::Normal,
                Box::leak(bytes.into_boxed_slice()),
            )
            .is_ok(),
            Err(_) => false,
        }
    })
}

/// One panel per series, sharing the time axis. `file` is a name inside `docs/`.
pub fn panels(file: &str, title: &str, time: &[f64], series: &[(&str, &[f64], RGBColor)]) {
    let path = format!("{}/docs/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = have_text();
    let root = BitMapBackend::new(&path, (1000, 300 * series.len() as u32)).into_drawing_area();
    root.fill(&WHITE).expect("draw");
    let (t0, t1) = (time[0], time[time.len() - 1]);
    for (panel, (label, ys, color)) in root.split_evenly((series.len(), 1)).iter().zip(series) {
        let lo = ys.iter().copied().fold(f64::MAX, f64::min);
        let hi = ys.iter().copied().fold(f64::MIN, f64::max);
        let pad = 0.05 * (hi - lo).max(1e-9);
        let mut b = ChartBuilder::on(panel);
        b.margin(10);
        if text {
            b.caption(format!("{title}: {label}"), ("sans-serif", 18))
                .x_label_area_size(30)
                .y_label_area_size(60);
        }
        let mut chart = b
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
            .expect("chart");
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc("time [s]");
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().expect("mesh");
        chart
            .draw_series(LineSeries::new(
                time.iter().copied().zip(ys.iter().copied()),
                *color,
            ))
            .expect("series");
    }
    root.present().expect("write png");
}
