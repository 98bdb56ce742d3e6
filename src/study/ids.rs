//! Node ids. A node computed once per speed is `<prefix>@<speed label>` ([`PerSpeed`]); one
//! computed once per receiver is `<id>/<receiver name>` ([`super::receivers::part_id`]); the
//! others have one fixed id each, a constant next to their stage.

/// The label of a speed in node ids: `350kmh` (whole km/h), `327.5kmh` otherwise.
pub fn speed_label(kmh: f64) -> String {
    if (kmh - kmh.round()).abs() < 1e-9 {
        format!("{}kmh", kmh.round() as i64)
    } else {
        format!("{kmh}kmh")
    }
}

/// The nodes computed once per speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PerSpeed {
    /// `track.point_receptance@v`: exact point receptances for the figures.
    PointReceptance,
    /// `track.receptance@v`: the Fourier coefficients of the moving-load receptance.
    TrackReceptance,
    /// `wheelset.receptance@v`: the rotating wheelset's contact receptances.
    WheelsetReceptance,
    /// `forces@v`: the wheel/rail forces.
    Forces,
    /// `wheel.power@v`: the wheel's sound power per unit force.
    WheelPower,
    /// `noise.wheel_transfer@v/<receiver>`: the wheel's band integrals per unit source.
    WheelTransfer,
    /// `noise@v`: the pass-by band energies (and `noise@v/<receiver>`, its parts).
    Noise,
    /// `noise.history@v/<receiver>`: the pass-by time history by band.
    History,
    /// `track.power@v`: the track's sound power under the train.
    TrackPower,
}

impl PerSpeed {
    /// The id's prefix, up to and including `@`.
    pub const fn prefix(self) -> &'static str {
        match self {
            PerSpeed::PointReceptance => "track.point_receptance@",
            PerSpeed::TrackReceptance => "track.receptance@",
            PerSpeed::WheelsetReceptance => "wheelset.receptance@",
            PerSpeed::Forces => "forces@",
            PerSpeed::WheelPower => "wheel.power@",
            PerSpeed::WheelTransfer => "noise.wheel_transfer@",
            PerSpeed::Noise => "noise@",
            PerSpeed::History => "noise.history@",
            PerSpeed::TrackPower => "track.power@",
        }
    }

    /// The node's id at `kmh`.
    pub fn at(self, kmh: f64) -> String {
        format!("{}{}", self.prefix(), speed_label(kmh))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_read_as_before() {
        assert_eq!(PerSpeed::Forces.at(350.0), "forces@350kmh");
        assert_eq!(PerSpeed::Noise.at(327.5), "noise@327.5kmh");
        assert_eq!(
            PerSpeed::PointReceptance.at(0.0),
            "track.point_receptance@0kmh"
        );
    }
}
