//! The default high-speed wheelset (Section III.A, Fig. 6), described by dimensions and meshed as
//! quadrilateral blocks.
//!
//! The paper gives the running radius (0.43 m), the mass (1105 kg), the material and the first
//! bending frequency (about 68 Hz) but no drawing. The default dimensions are those of a typical
//! 860 mm high-speed wheel on a hollow axle (CRH2/Shinkansen type; EN 13715 rim and flange, EN
//! 13260 back-to-back geometry), except three that are tuned so that the mass and the
//! first bending frequency (1105.6 kg and 68.7 Hz at the default mesh size of 10 mm) match the paper:
//!
//! | dimension | value | source |
//! |---|---|---|
//! | running radius | 0.43 m | paper, Section III.A |
//! | contact spacing | 1.5 m | paper (running circles 70 mm outside the flange backs) |
//! | rim width | 0.135 m | EN 13715 standard rim |
//! | flange height / thickness | 0.028 / 0.0325 m | EN 13715 (S1002 profile, nominal) |
//! | flange back to running circle | 0.070 m | EN 13715 |
//! | web thickness at hub / rim | 0.045 / 0.028 m | typical straight web |
//! | hub width | 0.18 m | typical |
//! | wheel seat radius | 0.10 m | typical (Ø 200 mm) |
//! | journal radius, axle half-length | 0.065 m, 1.09 m | typical (Ø 130 mm journals) |
//! | axle body radius | 0.071 m | **tuned** (first bending 68 Hz) |
//! | rim radial thickness | 0.086 m | **tuned** (mass) |
//! | web fillets (45° chamfers) | 0.025 m | typical transition radius; removes the re-entrant corners that spoil mesh convergence |
//! | hub outer radius, bore radius | 0.168 m, 0.02 m | **tuned** (mass) |
//!
//! The tuned axle body (Ø 142 mm) is slimmer than that of a real high-speed axle (Ø 170–190 mm)
//! and the rim thicker than a new rim (65–75 mm): with typical dimensions (axle body Ø 185 mm,
//! rim 70 mm) the first bending mode is near 110 Hz and the mass near 1090 kg. The paper's wheelset evidently has more bending
//! compliance or diametral inertia than a bare wheel/axle body of typical dimensions; matching its
//! two published figures was preferred. Optional axle-mounted brake discs are available.
//!
//! The tread is cylindrical at the running radius (conicity is irrelevant to vertical dynamics);
//! the flange is a trapezoid; the web is straight between its hub and rim attachments.

use crate::mesh::{mesh_blocks, Block, Mesh};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// A symmetric wheelset: running radius, contact spacing and the dimensions of Fig. 6. Axial
/// positions `y` are measured from the wheelset centre; the right wheel is at `y > 0`, the left
/// one is its mirror image.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WheelsetShape {
    /// Running (tread) radius R at the contact (m).
    pub running_radius_m: f64,
    /// Distance between the contact points (running circles) (m).
    pub contact_spacing_m: f64,
    /// The other dimensions.
    pub dims: Dimensions,
}

/// Dimensions of the wheels and the axle (m); `[wheelset.shape]` in `pipeline.toml`, every
/// field defaulting to the table above.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Dimensions {
    /// Distance from the inner (flange-back) face of the rim to the running circle.
    pub flange_back_to_contact_m: f64,
    /// Axial width of the rim.
    pub rim_width_m: f64,
    /// Radial thickness of the rim below the tread.
    pub rim_thickness_m: f64,
    /// Flange height above the tread.
    pub flange_height_m: f64,
    /// Flange thickness at its root.
    pub flange_thickness_m: f64,
    /// Web thickness at the hub.
    pub web_thickness_hub_m: f64,
    /// Web thickness at the rim.
    pub web_thickness_rim_m: f64,
    /// Axial offset of the web centre at the rim from the rim centre (+ outward).
    pub web_offset_rim_m: f64,
    /// Axial offset of the web centre at the hub from the hub centre (+ outward).
    pub web_offset_hub_m: f64,
    /// Radius of the fillets between the web and the hub and rim (0 for sharp corners).
    pub fillet_radius_m: f64,
    /// Hub outer radius.
    pub hub_radius_m: f64,
    /// Hub axial width.
    pub hub_width_m: f64,
    /// Axial offset of the hub centre from the rim centre (+ outward).
    pub hub_offset_m: f64,
    /// Wheel seat (hub bore) radius.
    pub seat_radius_m: f64,
    /// Axle body radius between the wheels.
    pub axle_body_radius_m: f64,
    /// Journal radius outboard of the wheels.
    pub journal_radius_m: f64,
    /// Axle bore radius (0 for a solid axle).
    pub bore_radius_m: f64,
    /// Half-length of the axle.
    pub axle_half_length_m: f64,
    /// Axle-mounted brake discs (a pair, mirrored): centre position `y` of the right disc.
    pub brake_disc_y_m: Option<f64>,
    /// Outer radius of the brake discs.
    pub brake_disc_radius_m: f64,
    /// Equivalent solid thickness of the brake discs (a ventilated disc's mass per area / ρ).
    pub brake_disc_thickness_m: f64,
}

impl Default for Dimensions {
    fn default() -> Self {
        Dimensions {
            flange_back_to_contact_m: 0.07,
            rim_width_m: 0.135,
            rim_thickness_m: 0.086,
            flange_height_m: 0.028,
            flange_thickness_m: 0.0325,
            web_thickness_hub_m: 0.045,
            web_thickness_rim_m: 0.028,
            web_offset_rim_m: -0.01,
            web_offset_hub_m: 0.0,
            fillet_radius_m: 0.025,
            hub_radius_m: 0.168,
            hub_width_m: 0.18,
            hub_offset_m: 0.0,
            seat_radius_m: 0.10,
            axle_body_radius_m: 0.071,
            journal_radius_m: 0.065,
            bore_radius_m: 0.02,
            axle_half_length_m: 1.09,
            brake_disc_y_m: None,
            brake_disc_radius_m: 0.32,
            brake_disc_thickness_m: 0.04,
        }
    }
}

impl Default for WheelsetShape {
    fn default() -> Self {
        WheelsetShape {
            running_radius_m: 0.43,
            contact_spacing_m: 1.5,
            dims: Dimensions::default(),
        }
    }
}

/// A geometric inconsistency in the dimensions: the field and what is required.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {message}")]
pub struct ShapeError {
    /// Field name.
    pub field: &'static str,
    /// Value.
    pub value: f64,
    /// What is allowed.
    pub message: String,
}

/// The error naming `field`.
fn shape_err<T>(field: &'static str, value: f64, message: &str) -> Result<T, ShapeError> {
    Err(ShapeError {
        field,
        value,
        message: message.into(),
    })
}

impl WheelsetShape {
    /// Axial extent of the right rim: (inner face, outer face).
    pub fn rim_y(&self) -> (f64, f64) {
        let y_in = 0.5 * self.contact_spacing_m - self.dims.flange_back_to_contact_m;
        (y_in, y_in + self.dims.rim_width_m)
    }

    /// Check that the dimensions describe a body that can be meshed.
    pub fn check(&self) -> Result<(), ShapeError> {
        let err = shape_err::<()>;
        let fields = [
            ("running_radius_m", self.running_radius_m),
            ("contact_spacing_m", self.contact_spacing_m),
            (
                "flange_back_to_contact_m",
                self.dims.flange_back_to_contact_m,
            ),
            ("rim_width_m", self.dims.rim_width_m),
            ("rim_thickness_m", self.dims.rim_thickness_m),
            ("flange_height_m", self.dims.flange_height_m),
            ("flange_thickness_m", self.dims.flange_thickness_m),
            ("web_thickness_hub_m", self.dims.web_thickness_hub_m),
            ("web_thickness_rim_m", self.dims.web_thickness_rim_m),
            ("hub_radius_m", self.dims.hub_radius_m),
            ("hub_width_m", self.dims.hub_width_m),
            ("seat_radius_m", self.dims.seat_radius_m),
            ("axle_body_radius_m", self.dims.axle_body_radius_m),
            ("journal_radius_m", self.dims.journal_radius_m),
            ("axle_half_length_m", self.dims.axle_half_length_m),
        ];
        for (f, v) in fields {
            if !(v.is_finite() && v > 0.0) {
                return err(f, v, "must be a positive length in metres");
            }
        }
        if !(self.dims.bore_radius_m >= 0.0 && self.dims.bore_radius_m < self.dims.journal_radius_m)
        {
            return err(
                "bore_radius_m",
                self.dims.bore_radius_m,
                "must be ≥ 0 and below journal_radius_m",
            );
        }
        if !(self.dims.journal_radius_m < self.dims.axle_body_radius_m
            && self.dims.axle_body_radius_m < self.dims.seat_radius_m)
        {
            return err(
                "axle_body_radius_m",
                self.dims.axle_body_radius_m,
                "radii must increase: journal < axle body < wheel seat",
            );
        }
        if self.dims.seat_radius_m >= self.dims.hub_radius_m {
            return err(
                "hub_radius_m",
                self.dims.hub_radius_m,
                "must exceed seat_radius_m",
            );
        }
        let r_rim = self.running_radius_m - self.dims.rim_thickness_m;
        if r_rim <= self.dims.hub_radius_m {
            return err(
                "rim_thickness_m",
                self.dims.rim_thickness_m,
                "the rim must end above the hub (running radius − rim thickness > hub radius)",
            );
        }
        let (yi, yo) = self.rim_y();
        let yc = 0.5 * self.contact_spacing_m;
        if !(yc > yi + self.dims.flange_thickness_m + 1e-4 && yc < yo - 1e-4) {
            return err(
                "flange_back_to_contact_m",
                self.dims.flange_back_to_contact_m,
                "the running circle must lie on the tread, between the flange root and the rim's outer face",
            );
        }
        let rim_c = 0.5 * (yi + yo);
        let (w1, w2) = self.web_at_rim();
        if !(w1 > yi + 1e-4 && w2 < yo - 1e-4) {
            return err(
                "web_offset_rim_m",
                self.dims.web_offset_rim_m,
                "the web must attach within the rim width",
            );
        }
        let (h1, h2) = self.hub_span(rim_c)?;
        self.check_brake_discs(h1)?;
        let (v1, v2) = self.web_at_hub();
        if !(v1 > h1 + 1e-4 && v2 < h2 - 1e-4) {
            return err(
                "web_offset_hub_m",
                self.dims.web_offset_hub_m,
                "the web must attach within the hub width",
            );
        }
        let rho = self.dims.fillet_radius_m;
        if !(rho >= 0.0
            && v1 - rho > h1 + 1e-4
            && v2 + rho < h2 - 1e-4
            && w1 - rho > yi + 1e-4
            && w2 + rho < yo - 1e-4
            && 2.0 * rho < r_rim - self.dims.hub_radius_m - 1e-4)
        {
            return err(
                "fillet_radius_m",
                rho,
                "must be ≥ 0 and small enough for the fillets to fit on the hub, the rim and the web",
            );
        }
        Ok(())
    }

    /// The right hub's axial extent `(h1, h2)` for the rim centred at `rim_c`, if it sits on the
    /// axle outboard of its centre.
    fn hub_span(&self, rim_c: f64) -> Result<(f64, f64), ShapeError> {
        // Wheels so close together that even a centred hub would cross the axle's centre: the
        // contact spacing, not the hub, is what does not fit this shape.
        if rim_c - 0.5 * self.dims.hub_width_m <= 1e-3 {
            return shape_err(
                "contact_spacing_m",
                self.contact_spacing_m,
                &format!(
                    "puts the rims at y = ±{rim_c:.3} m, too close for the default shape's hubs \
                     ({:.3} m wide) to sit on the axle: the default shape is a standard-gauge \
                     wheelset (contact spacing about 1.5 m); for another body give its mesh \
                     (wheelset.mesh)",
                    self.dims.hub_width_m
                ),
            );
        }
        let hc = rim_c + self.dims.hub_offset_m;
        let (h1, h2) = (
            hc - 0.5 * self.dims.hub_width_m,
            hc + 0.5 * self.dims.hub_width_m,
        );
        if h1 <= 1e-3 || h2 >= self.dims.axle_half_length_m - 1e-3 {
            return shape_err(
                "hub_offset_m",
                self.dims.hub_offset_m,
                "the hub must lie on the axle, outboard of its centre",
            );
        }
        Ok((h1, h2))
    }

    /// The brake discs, if any, on the axle body between the hubs (the right hub from `h1`).
    fn check_brake_discs(&self, h1: f64) -> Result<(), ShapeError> {
        let Some(yd) = self.dims.brake_disc_y_m else {
            return Ok(());
        };
        let t = 0.5 * self.dims.brake_disc_thickness_m;
        if !(yd - t > 1e-3 && yd + t < h1 - 1e-3) {
            return shape_err(
                "brake_disc_y_m",
                yd,
                "the discs must sit on the axle body between the wheel hubs, clear of the centre",
            );
        }
        let fits = self.dims.brake_disc_radius_m > self.dims.axle_body_radius_m
            && self.dims.brake_disc_radius_m < self.running_radius_m
            && self.dims.brake_disc_thickness_m > 0.0;
        if !fits {
            return shape_err(
                "brake_disc_radius_m",
                self.dims.brake_disc_radius_m,
                "must lie between the axle body radius and the running radius, with a positive thickness",
            );
        }
        Ok(())
    }

    fn web_at_rim(&self) -> (f64, f64) {
        let (yi, yo) = self.rim_y();
        let c = 0.5 * (yi + yo) + self.dims.web_offset_rim_m;
        (
            c - 0.5 * self.dims.web_thickness_rim_m,
            c + 0.5 * self.dims.web_thickness_rim_m,
        )
    }

    fn web_at_hub(&self) -> (f64, f64) {
        let (yi, yo) = self.rim_y();
        let c = 0.5 * (yi + yo) + self.dims.hub_offset_m + self.dims.web_offset_hub_m;
        (
            c - 0.5 * self.dims.web_thickness_hub_m,
            c + 0.5 * self.dims.web_thickness_hub_m,
        )
    }

    /// Mesh the whole wheelset (both wheels and the axle) with 8-node elements of edge length
    /// about `size` in the wheels and `2 size` in the axle. Node groups `contact_right` and
    /// `contact_left` hold the contact nodes.
    pub fn mesh(&self, size: f64) -> Result<Mesh, ShapeError> {
        self.check()?;
        if !(size.is_finite() && size > 0.0 && size <= 0.1) {
            return Err(ShapeError {
                field: "mesh_size_m",
                value: size,
                message: "must lie in (0, 0.1] m".into(),
            });
        }
        let mut b = Builder::default();
        for side in [1.0, -1.0] {
            self.add_wheel_and_seat(&mut b, side, size);
        }
        // Axle body between the wheels, split at the brake discs' faces.
        let h1 = self.hub_y().0;
        let mut ys = vec![-h1, h1];
        let disc = self.dims.brake_disc_y_m.map(|yd| {
            let t = 0.5 * self.dims.brake_disc_thickness_m;
            [yd - t, yd + t]
        });
        if let Some([d1, d2]) = disc {
            ys.extend([d1, d2, -d1, -d2]);
        }
        ys.sort_by(f64::total_cmp);
        let rads = self.axle_levels(self.dims.axle_body_radius_m);
        for yw in ys.windows(2) {
            for w in rads.windows(2) {
                b.block([w[0], w[1]], [yw[0], yw[1]], 2.0 * size, true);
            }
        }
        if let Some([d1, d2]) = disc {
            for y in [[d1, d2], [-d2, -d1]] {
                b.block(
                    [self.dims.axle_body_radius_m, self.dims.brake_disc_radius_m],
                    y,
                    size,
                    false,
                );
            }
        }
        let mut mesh = mesh_blocks(&b.points, &b.blocks);
        let yc = 0.5 * self.contact_spacing_m;
        for (name, y) in [("contact_right", yc), ("contact_left", -yc)] {
            let (k, d) = mesh.nearest_node(self.running_radius_m, y);
            debug_assert!(d < 1e-9);
            mesh.groups.insert(name.into(), vec![k]);
        }
        Ok(mesh)
    }

    fn hub_y(&self) -> (f64, f64) {
        let (yi, yo) = self.rim_y();
        let hc = 0.5 * (yi + yo) + self.dims.hub_offset_m;
        (
            hc - 0.5 * self.dims.hub_width_m,
            hc + 0.5 * self.dims.hub_width_m,
        )
    }

    /// Radial levels of the axle from the bore (or axis) up to `top`, through every smaller
    /// axle radius (so that neighbouring columns conform).
    fn axle_levels(&self, top: f64) -> Vec<f64> {
        let mut v = vec![self.dims.bore_radius_m];
        for r in [
            self.dims.journal_radius_m,
            self.dims.axle_body_radius_m,
            self.dims.seat_radius_m,
        ] {
            if r <= top + 1e-12 {
                v.push(r);
            }
        }
        v
    }

    fn add_wheel_and_seat(&self, b: &mut Builder, side: f64, size: f64) {
        let r = self.running_radius_m;
        let r_rim = r - self.dims.rim_thickness_m;
        let (yi, yo) = self.rim_y();
        let (h1, h2) = self.hub_y();
        let (v1, v2) = self.web_at_hub();
        let (w1, w2) = self.web_at_rim();
        let yc = 0.5 * self.contact_spacing_m;
        let yf = yi + self.dims.flange_thickness_m;
        let rho = self.dims.fillet_radius_m;
        // Hub and wheel seat: columns split at the web attachment and the fillet ends.
        let mut hub_ys = vec![
            h1,
            v1 - rho,
            v1 - 0.5 * rho,
            v1,
            v2,
            v2 + 0.5 * rho,
            v2 + rho,
            h2,
        ];
        hub_ys.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        for w in hub_ys.windows(2) {
            let ys = [w[0], w[1]];
            let levels = self.axle_levels(self.dims.seat_radius_m);
            for l in levels.windows(2) {
                b.block_side(side, [l[0], l[1]], ys, 2.0 * size, true);
            }
            b.block_side(
                side,
                [self.dims.seat_radius_m, self.dims.hub_radius_m],
                ys,
                size,
                false,
            );
        }
        // Journal outboard of the hub.
        b.block_side(
            side,
            [self.dims.bore_radius_m, self.dims.journal_radius_m],
            [h2, self.dims.axle_half_length_m],
            2.0 * size,
            true,
        );
        // Web: a straight quadrilateral from the hub to the rim, split where the fillets end.
        let hr = self.dims.hub_radius_m;
        let face = |y0: f64, y1: f64, r: f64| y0 + (y1 - y0) * (r - hr) / (r_rim - hr);
        let face_at =
            |u: [f64; 2], v: [f64; 2], r: f64| u[1] + (v[1] - u[1]) * (r - u[0]) / (v[0] - u[0]);
        let mut rs = vec![
            hr,
            hr + 0.5 * rho,
            hr + rho,
            r_rim - rho,
            r_rim - 0.5 * rho,
            r_rim,
        ];
        rs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        for w in rs.windows(2) {
            b.quad_side(
                side,
                [
                    [w[0], face(v1, w1, w[0])],
                    [w[1], face(v1, w1, w[1])],
                    [w[1], face(v2, w2, w[1])],
                    [w[0], face(v2, w2, w[0])],
                ],
                size,
            );
        }
        // Fillets in the four re-entrant corners web/hub and web/rim: 45° chamfers of leg ρ
        // (a triangle corner P, web point A, hub or rim point Q), each meshed as three
        // quadrilaterals about its centroid.
        if rho > 0.0 {
            let corners = [
                ([hr, v1], [hr + rho, face(v1, w1, hr + rho)], [hr, v1 - rho]),
                ([hr, v2], [hr + rho, face(v2, w2, hr + rho)], [hr, v2 + rho]),
                (
                    [r_rim, w1],
                    [r_rim - rho, face(v1, w1, r_rim - rho)],
                    [r_rim, w1 - rho],
                ),
                (
                    [r_rim, w2],
                    [r_rim - rho, face(v2, w2, r_rim - rho)],
                    [r_rim, w2 + rho],
                ),
            ];
            for (p, a, q) in corners {
                let mid = |u: [f64; 2], v: [f64; 2]| [0.5 * (u[0] + v[0]), 0.5 * (u[1] + v[1])];
                let g = [(p[0] + a[0] + q[0]) / 3.0, (p[1] + a[1] + q[1]) / 3.0];
                let (pa, aq, qp) = (mid(p, a), mid(a, q), mid(q, p));
                // The web-face midpoint must be the node of the split web block.
                let pa = [
                    pa[0],
                    if p[0] < a[0] {
                        face_at(p, a, pa[0])
                    } else {
                        face_at(a, p, pa[0])
                    },
                ];
                b.quad_side(side, [p, pa, g, qp], size);
                b.quad_side(side, [pa, a, aq, g], size);
                b.quad_side(side, [qp, g, aq, q], size);
            }
        }
        // Rim, split at the flange root, the web and the contact.
        let mut ys = vec![
            yi,
            yf,
            w1 - rho,
            w1 - 0.5 * rho,
            w1,
            w2,
            w2 + 0.5 * rho,
            w2 + rho,
            yc,
            yo,
        ];
        ys.sort_by(f64::total_cmp);
        ys.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        for w in ys.windows(2) {
            b.block_side(side, [r_rim, r], [w[0], w[1]], size, false);
        }
        // Flange: a trapezoid on the tread at the inner face, split where the rim is (so that
        // its root conforms to the tread).
        let top = 0.4 * self.dims.flange_thickness_m;
        let top_y = |y: f64| yi + (y - yi) / (yf - yi) * top;
        for w in ys.windows(2).filter(|w| w[1] <= yf + 1e-12) {
            b.quad_side(
                side,
                [
                    [r, w[0]],
                    [r + self.dims.flange_height_m, top_y(w[0])],
                    [r + self.dims.flange_height_m, top_y(w[1])],
                    [r, w[1]],
                ],
                size,
            );
        }
    }
}

#[derive(Default)]
struct Builder {
    points: Vec<[f64; 2]>,
    index: HashMap<(i64, i64), usize>,
    blocks: Vec<Block>,
}

impl Builder {
    fn point(&mut self, r: f64, y: f64) -> usize {
        let key = ((r * 1e9).round() as i64, (y * 1e9).round() as i64);
        let n = self.points.len();
        *self.index.entry(key).or_insert_with(|| {
            self.points.push([r, y]);
            n
        })
    }

    /// A block with corners (r0, y0), (r1, y0), (r1, y1), (r0, y1); `_axle` for readability.
    fn block(&mut self, r: [f64; 2], y: [f64; 2], size: f64, _axle: bool) {
        let c = [
            self.point(r[0], y[0]),
            self.point(r[1], y[0]),
            self.point(r[1], y[1]),
            self.point(r[0], y[1]),
        ];
        self.blocks.push(Block {
            corners: c,
            size,
            counts: None,
        });
    }

    /// A rectangle on one side (y mirrored for side = −1, corners kept counter-clockwise).
    fn block_side(&mut self, side: f64, r: [f64; 2], y: [f64; 2], size: f64, axle: bool) {
        if side > 0.0 {
            self.block(r, y, size, axle);
        } else {
            self.block(r, [-y[1], -y[0]], size, axle);
        }
    }

    /// A general convex quadrilateral on one side (corners reordered counter-clockwise).
    fn quad_side(&mut self, side: f64, p: [[f64; 2]; 4], size: f64) {
        let p = p.map(|q| [q[0], side * q[1]]);
        let area: f64 = (0..4)
            .map(|i| p[i][0] * p[(i + 1) % 4][1] - p[(i + 1) % 4][0] * p[i][1])
            .sum();
        let p = if area < 0.0 {
            [p[0], p[3], p[2], p[1]]
        } else {
            p
        };
        let c = p.map(|q| self.point(q[0], q[1]));
        self.blocks.push(Block {
            corners: c,
            size,
            counts: None,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_mesh_is_valid_symmetric_and_has_contacts() {
        let s = WheelsetShape::default();
        let mut m = s.mesh(0.02).unwrap();
        m.validate().unwrap();
        let r = m.groups["contact_right"][0];
        let l = m.groups["contact_left"][0];
        assert_eq!(m.nodes[r], [0.43, 0.75]);
        assert_eq!(m.nodes[l], [0.43, -0.75]);
        // Mirror symmetry: the first moment about y = 0 vanishes.
        let my = m.integrate(|r, y| r * y);
        assert!(my.abs() < 1e-12, "{my}");
    }

    #[test]
    fn inconsistent_dimensions_are_named() {
        let mut s = WheelsetShape::default();
        s.dims.rim_thickness_m = 0.3;
        let e = s.mesh(0.02).unwrap_err();
        assert_eq!(e.field, "rim_thickness_m");
        let mut s = WheelsetShape::default();
        s.dims.bore_radius_m = -0.01;
        assert_eq!(s.mesh(0.02).unwrap_err().field, "bore_radius_m");
        let e = WheelsetShape::default().mesh(0.0).unwrap_err();
        assert_eq!(e.field, "mesh_size_m");
        // Wheels too close for the default hubs: the spacing is named, not the hub's offset.
        let s = WheelsetShape {
            contact_spacing_m: 0.1,
            ..WheelsetShape::default()
        };
        let e = s.mesh(0.02).unwrap_err();
        assert_eq!(e.field, "contact_spacing_m", "{}", e.message);
        assert!(e.message.contains("wheelset.mesh"), "{}", e.message);
    }
}
