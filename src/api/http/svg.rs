//! SVG figures (`Accept: image/svg+xml`), drawn with plotters' SVG backend: the weighted force
//! densities of a `POST /tvi` answer (the paper's Figure 4) and the weightings of a profile (its
//! Figure 1), over one-third-octave bands on a logarithmic frequency axis.

use plotters::prelude::*;

use crate::domain::profile::WeightingSet;
use crate::domain::reference::ForceDensity;
use crate::domain::spectrum::BandSpectrum;

/// One line of a panel: (frequency in Hz, level in dB) per band.
pub(crate) struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// One chart of a figure.
pub(crate) struct Panel {
    pub title: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

const PANEL_WIDTH: u32 = 560;
const HEIGHT: u32 = 420;

/// The figure as an SVG document, panels side by side.
pub(crate) fn render_svg(panels: &[Panel]) -> Result<String, String> {
    render(panels, Layout::SideBySide)
}

/// The figure as an SVG document, panels one below the other: for print, where a panel is as
/// wide as the page and its text stays at its own size (side by side on A4, 12 px labels print
/// at about 5.5 pt; one panel to the width, at about 9 pt).
pub(crate) fn render_svg_stacked(panels: &[Panel]) -> Result<String, String> {
    render(panels, Layout::Stacked)
}

#[derive(Clone, Copy)]
enum Layout {
    SideBySide,
    Stacked,
}

fn render(panels: &[Panel], layout: Layout) -> Result<String, String> {
    let mut svg = String::new();
    {
        let count = panels.len().max(1);
        let (size, grid) = match layout {
            Layout::SideBySide => ((PANEL_WIDTH * count as u32, HEIGHT), (1, count)),
            Layout::Stacked => ((PANEL_WIDTH, HEIGHT * count as u32), (count, 1)),
        };
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let areas = root.split_evenly(grid);
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel).map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let levels = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1));
    let (low, high) = levels.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), l| {
        (lo.min(l), hi.max(l))
    });
    // 10 dB steps around the data; a flat or empty figure still gets a 10 dB range.
    let (low, high) = if low.is_finite() {
        (
            (low / 10.0).floor() * 10.0,
            ((high / 10.0).ceil() * 10.0).max(low + 10.0),
        )
    } else {
        (0.0, 10.0)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d((0.8f64..400.0).log_scale(), low..high)?;
    chart
        .configure_mesh()
        .x_desc("Frequency (Hz)")
        .y_desc(&panel.y_label)
        .x_label_formatter(&|f| format!("{f}"))
        .draw()?;
    for (index, series) in panel.series.iter().enumerate() {
        let color = Palette99::pick(index).to_rgba();
        chart
            .draw_series(LineSeries::new(
                series.points.iter().copied(),
                color.stroke_width(2),
            ))?
            .label(series.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        chart.draw_series(
            series
                .points
                .iter()
                .map(|&point| Circle::new(point, 2, color.filled())),
        )?;
    }
    if !panel.series.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// L_F + W_F of each vehicle over the weighting's bands.
fn weighted<W: crate::domain::reference::Quantity>(
    vehicles: &[(String, BandSpectrum<ForceDensity>)],
    weighting: &BandSpectrum<W>,
) -> Vec<Series> {
    vehicles
        .iter()
        .map(|(name, force_density)| Series {
            name: name.clone(),
            points: weighting
                .iter()
                .filter_map(|(band, w)| Some((band.nominal_hz(), force_density.get(band)? + w)))
                .collect(),
        })
        .collect()
}

/// The paper's Figure 4: L_F + W_F,1 and L_F + W_F,2 of each vehicle, whose energetic sums are
/// TVI_1 and TVI_2.
pub(crate) fn weighted_force_densities(
    vehicles: &[(String, BandSpectrum<ForceDensity>)],
    weighting: &WeightingSet,
) -> Vec<Panel> {
    vec![
        Panel {
            title: "Vibration: L_F + W_F,1".into(),
            y_label: "dB(W_m) re 5e-8 m/s".into(),
            series: weighted(vehicles, &weighting.vibration),
        },
        Panel {
            title: "Ground-borne noise: L_F + W_F,2".into(),
            y_label: "dB(A) re 2e-5 Pa".into(),
            series: weighted(vehicles, &weighting.noise),
        },
    ]
}

/// The paper's Figure 1: a profile's W_F,1 and W_F,2.
pub(crate) fn profile_weightings(name: &str, weighting: &WeightingSet) -> Vec<Panel> {
    let points = |levels: Vec<(crate::domain::bands::Band, f64)>| {
        levels
            .into_iter()
            .map(|(band, level)| (band.nominal_hz(), level))
            .collect()
    };
    vec![Panel {
        title: format!("Weightings of profile {name}"),
        y_label: "dB re 5e-8 (m/s)/(N/m^0.5) and 2e-5 Pa/(N/m^0.5)".into(),
        series: vec![
            Series {
                name: "W_F,1 (vibration)".into(),
                points: points(weighting.vibration.iter().collect()),
            },
            Series {
                name: "W_F,2 (noise)".into(),
                points: points(weighting.noise.iter().collect()),
            },
        ],
    }]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::bands::Band;

    #[test]
    fn a_figure_is_an_svg_document_with_its_titles_and_legend() {
        let vehicles = vec![(
            "T1".to_string(),
            BandSpectrum::from_canonical(Band::all().map(|b| (b, 60.0))),
        )];
        let weighting = WeightingSet {
            vibration: BandSpectrum::from_canonical(Band::all().take(20).map(|b| (b, -10.0))),
            noise: BandSpectrum::from_canonical(Band::all().take(25).map(|b| (b, -30.0))),
        };
        let svg = render_svg(&weighted_force_densities(&vehicles, &weighting)).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
        for text in ["L_F + W_F,1", "L_F + W_F,2", "T1", "Frequency (Hz)"] {
            assert!(svg.contains(text), "{text} missing");
        }
    }
}
