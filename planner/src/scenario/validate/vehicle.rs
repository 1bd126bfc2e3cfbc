//! The vehicle's part of a scenario: `[vehicle]` of either kind and `[bodies]` (boxes or
//! points, the link's box).

use quadload_physics::bodies::BodyKind;
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::vehicle::Vehicle;
use quadload_physics::{Link, Params};
use toml::Value;

use super::super::file::{BodiesFile, BoxFile, ScenarioFile, VehicleFile};
use super::super::model::DEFAULT_LINK_DIAMETER;
use super::values::positive;
use super::Checker;
use super::{Result, VehicleFacts};
use crate::geometry::BoxBody;

impl Checker<'_> {
    /// `[bodies]`: a table per body of the vehicle (the link's optional), no others.
    pub(super) fn bodies<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
        &self,
        bodies: &BodiesFile,
        facts: &VehicleFacts,
    ) -> Result<Vec<(BodyKind, BoxBody)>> {
        let has = |kind| V::BODIES.contains(&kind);
        let names: Vec<&str> = V::BODIES.iter().map(|b| b.name()).collect();
        for (kind, present) in [
            (BodyKind::Quadrotor, bodies.quadrotor.is_some()),
            (BodyKind::Load, bodies.load.is_some()),
            (BodyKind::Link, bodies.link.is_some()),
        ] {
            if present && !has(kind) {
                return Err(self.unknown(
                    &format!("bodies.{}", kind.name()),
                    &format!("{} (the bodies of the {})", names.join(", "), V::NAME),
                ));
            }
        }
        let mut checked = Vec::with_capacity(V::BODIES.len());
        for &kind in V::BODIES {
            let body = match kind {
                BodyKind::Quadrotor => self.box_body(
                    "bodies.quadrotor",
                    self.section("bodies.quadrotor", &bodies.quadrotor)?,
                )?,
                BodyKind::Load => {
                    self.box_body("bodies.load", self.section("bodies.load", &bodies.load)?)?
                }
                BodyKind::Link => {
                    let diameter = match &bodies.link {
                        Some(link) => self
                            .number_where(
                                "bodies.link.diameter",
                                link.diameter.as_ref(),
                                "a number > 0",
                                positive,
                            )?
                            .unwrap_or(DEFAULT_LINK_DIAMETER),
                        None => DEFAULT_LINK_DIAMETER,
                    };
                    BoxBody {
                        width: diameter,
                        height: facts.link_length,
                    }
                }
            };
            checked.push((kind, body));
        }
        Ok(checked)
    }

    /// `[vehicle]` of `kind = "quadrotor"`: `m_Q`, `J_Q`, `l_Q`, `g` (defaults those of
    /// [`QuadrotorParams::default`]); the load's parameters and the load's bounds are refused.
    pub(super) fn quadrotor(&self, file: &ScenarioFile) -> Result<QuadrotorParams> {
        let mut params = QuadrotorParams::default();
        let expected = "kind, m_Q, J_Q, l_Q, g (the quadrotor has no load)";
        if let Some(vehicle) = &file.vehicle {
            for (key, value) in vehicle.numbers() {
                let field = match key {
                    "m_Q" => &mut params.m_q,
                    "J_Q" => &mut params.j_q,
                    "l_Q" => &mut params.l_q,
                    "g" => &mut params.g,
                    _ if value.is_some() => {
                        return Err(self.unknown(&format!("vehicle.{key}"), expected))
                    }
                    _ => continue,
                };
                if let Some(number) = self.number(&format!("vehicle.{key}"), value)? {
                    *field = number;
                }
            }
            if vehicle.link.is_some() {
                return Err(self.unknown("vehicle.link", expected));
            }
            params.validate().map_err(|error| {
                let written = vehicle
                    .numbers()
                    .into_iter()
                    .find(|(key, _)| *key == error.name)
                    .and_then(|(_, value)| value);
                let value = written.map_or_else(|| error.value.to_string(), Value::to_string);
                self.invalid(&format!("vehicle.{}", error.name), value, error.expected)
            })?;
        }
        if let Some(bounds) = &file.bounds {
            let expected = "F_min, F_max, phi_Q_max, dphi_Q_max, world (the quadrotor has no load)";
            if bounds.phi_l_max.is_some() {
                return Err(self.unknown("bounds.phi_L_max", expected));
            }
            if bounds.t_min.is_some() {
                return Err(self.unknown("bounds.T_min", expected));
            }
        }
        Ok(params)
    }

    pub(super) fn vehicle(&self, vehicle: &VehicleFile) -> Result<Params> {
        let mut params = Params::default();
        let numbers = vehicle.numbers();
        for ((key, value), field) in numbers.iter().zip([
            &mut params.m_q,
            &mut params.m_l,
            &mut params.l,
            &mut params.j_q,
            &mut params.l_q,
            &mut params.g,
        ]) {
            if let Some(number) = self.number(&format!("vehicle.{key}"), *value)? {
                *field = number;
            }
        }
        params.link = match self.string("vehicle.link", vehicle.link.as_ref())? {
            None | Some("cable") => Link::Cable,
            Some("rod") => Link::RigidRod,
            Some(other) => {
                return Err(self.invalid(
                    "vehicle.link",
                    format!("{other:?}"),
                    "\"cable\" or \"rod\"",
                ))
            }
        };
        params.validate().map_err(|error| {
            // Quote the value as written in the file when it is there.
            let written = numbers
                .iter()
                .find(|(key, _)| *key == error.name)
                .and_then(|(_, value)| *value);
            let value = written.map_or_else(|| error.value.to_string(), Value::to_string);
            self.invalid(&format!("vehicle.{}", error.name), value, error.expected)
        })?;
        Ok(params)
    }

    /// A box (`width`, `height`, both > 0) or `shape = "point"` (a box of no extent; no
    /// width or height then).
    pub(super) fn box_body(&self, path: &str, body: &BoxFile) -> Result<BoxBody> {
        let shape_path = format!("{path}.shape");
        match self.string(&shape_path, body.shape.as_ref())? {
            None | Some("box") => {}
            Some("point") => {
                for (key, value) in [("width", &body.width), ("height", &body.height)] {
                    if let Some(value) = value {
                        return Err(self.invalid(
                            &format!("{path}.{key}"),
                            value,
                            "no width or height for shape = \"point\"",
                        ));
                    }
                }
                return Ok(BoxBody {
                    width: 0.0,
                    height: 0.0,
                });
            }
            Some(other) => {
                return Err(self.invalid(
                    &shape_path,
                    format!("{other:?}"),
                    "\"box\" (the default: width and height) or \"point\"",
                ))
            }
        }
        Ok(BoxBody {
            width: self.require_number_where(
                &format!("{path}.width"),
                body.width.as_ref(),
                "a number > 0",
                positive,
            )?,
            height: self.require_number_where(
                &format!("{path}.height"),
                body.height.as_ref(),
                "a number > 0",
                positive,
            )?,
        })
    }
}
