//! Spatial (6D) algebra after Featherstone, *Rigid Body Dynamics Algorithms* (RBDA):
//! motion vectors (ω, v), force vectors (n, f), Plücker transforms stored as a rotation
//! and a translation, and rigid-body inertias stored as (m, h = m c, Ī_O). All types are
//! fixed-size and `Copy`, so the algorithms allocate nothing.

use nalgebra::{Matrix3, Vector3};

/// A 3-vector.
pub type Vec3 = Vector3<f64>;
/// A 3×3 matrix.
pub type Mat3 = Matrix3<f64>;

/// The cross-product matrix a× (a× b = a × b).
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// A spatial motion vector (angular ω, linear v of the body point at the frame origin).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Angular part ω.
    pub ang: Vec3,
    /// Linear part v_O.
    pub lin: Vec3,
}

/// A spatial force vector (moment n about the frame origin, force f).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Moment about the origin.
    pub ang: Vec3,
    /// Force.
    pub lin: Vec3,
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Self {
        Motion::default()
    }

    /// `self` scaled by `s`.
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }

    /// Sum.
    pub fn add(&self, o: &Motion) -> Motion {
        Motion {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }

    /// Motion cross product v ×ₘ m (RBDA (2.31)).
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.ang.cross(&m.ang),
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        }
    }

    /// Force cross product v ×* f (RBDA (2.32)).
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }

    /// Scalar product with a force (power).
    pub fn dot(&self, f: &Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }
}

impl Force {
    /// The zero force.
    pub fn zero() -> Self {
        Force::default()
    }

    /// Sum.
    pub fn add(&self, o: &Force) -> Force {
        Force {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
}

/// The Plücker transform ᴮX_A = rot(E) xlt(r) from A coordinates to B coordinates:
/// `e` rotates A coordinates into B coordinates, `r` is B's origin in A coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Xform {
    /// Rotation E (A → B coordinates).
    pub e: Mat3,
    /// Translation r (B's origin, in A coordinates).
    pub r: Vec3,
}

impl Default for Xform {
    fn default() -> Self {
        Xform::identity()
    }
}

impl Xform {
    /// The identity.
    pub fn identity() -> Self {
        Xform {
            e: Mat3::identity(),
            r: Vec3::zeros(),
        }
    }

    /// The transform to a frame placed at `translation` with axes `rotation` (columns:
    /// the new axes in old coordinates), as URDF's `<origin>` describes a joint frame.
    pub fn from_placement(rotation: &Mat3, translation: &Vec3) -> Self {
        Xform {
            e: rotation.transpose(),
            r: *translation,
        }
    }

    /// ᴮX_A m (RBDA Table 2.5).
    pub fn apply_motion(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.e * m.ang,
            lin: self.e * (m.lin - self.r.cross(&m.ang)),
        }
    }

    /// ᴮX_Aᵀ f: a force in B coordinates expressed in A coordinates.
    pub fn apply_transpose_force(&self, f: &Force) -> Force {
        let n = self.e.transpose() * f.ang;
        let fl = self.e.transpose() * f.lin;
        Force {
            ang: n + self.r.cross(&fl),
            lin: fl,
        }
    }

    /// The composition `self · other` (first `other`: A → B, then `self`: B → C).
    pub fn compose(&self, other: &Xform) -> Xform {
        Xform {
            e: self.e * other.e,
            r: other.r + other.e.transpose() * self.r,
        }
    }

    /// ᴮX_Aᵀ I ᴮX_A: an inertia in B coordinates expressed in A coordinates
    /// (RBDA Table 2.5, rigid-body inertia).
    pub fn transform_inertia_to_parent(&self, i: &Inertia) -> Inertia {
        let et = self.e.transpose();
        let y = et * i.h;
        let rx = skew(&self.r);
        let yx = skew(&y);
        let i_o = et * i.i_o * self.e - rx * yx - yx * rx - rx * rx * i.mass;
        Inertia {
            mass: i.mass,
            h: y + self.r * i.mass,
            i_o,
        }
    }
}

/// A rigid-body (or composite) spatial inertia about a frame's origin, in compact form:
/// mass m, first moment h = m c, rotational inertia Ī_O about the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass m.
    pub mass: f64,
    /// First moment h = m c (c the centre of mass).
    pub h: Vec3,
    /// Rotational inertia about the frame origin.
    pub i_o: Mat3,
}

impl Default for Inertia {
    fn default() -> Self {
        Inertia::zero()
    }
}

impl Inertia {
    /// No mass.
    pub fn zero() -> Self {
        Inertia {
            mass: 0.0,
            h: Vec3::zeros(),
            i_o: Mat3::zeros(),
        }
    }

    /// From the mass, the centre of mass c and the rotational inertia about c
    /// (parallel-axis theorem: Ī_O = Ī_c − m c× c×).
    pub fn from_com(mass: f64, com: &Vec3, i_com: &Mat3) -> Self {
        let cx = skew(com);
        Inertia {
            mass,
            h: com * mass,
            i_o: i_com - cx * cx * mass,
        }
    }

    /// Sum of two inertias in the same coordinates (composite bodies).
    pub fn add(&self, o: &Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            i_o: self.i_o + o.i_o,
        }
    }

    /// I · m: the momentum of a motion (RBDA (2.63)).
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            ang: self.i_o * m.ang + self.h.cross(&m.lin),
            lin: m.lin * self.mass - self.h.cross(&m.ang),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inertia_transform_is_x_transpose_i_x_on_every_motion() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..50 {
            let axis = Vec3::new(next(), next(), next()).normalize();
            let rotation =
                *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 3.0 * next())
                    .matrix();
            let x = Xform::from_placement(&rotation, &Vec3::new(next(), next(), next()));
            let a = Mat3::from_fn(|_, _| next());
            let i = Inertia::from_com(
                1.0 + next().abs(),
                &Vec3::new(next(), next(), next()),
                &(a * a.transpose()),
            );
            let v = Motion {
                ang: Vec3::new(next(), next(), next()),
                lin: Vec3::new(next(), next(), next()),
            };
            // f_A = ᴮX_Aᵀ (I_B (ᴮX_A v_A)) against (ᴮX_Aᵀ I_B ᴮX_A) v_A.
            let direct = x.apply_transpose_force(&i.mul_motion(&x.apply_motion(&v)));
            let parent = x.transform_inertia_to_parent(&i).mul_motion(&v);
            let err = (direct.ang - parent.ang).norm() + (direct.lin - parent.lin).norm();
            assert!(err < 1e-13, "{err}");
        }
    }
}
