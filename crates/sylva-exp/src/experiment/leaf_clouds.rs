//! Validation of leaf clouds: the crown shape, the leaves and their angle distribution.

use crate::schema::{LadDef, LeafDef, LeafShapeKind, ShapeDef};
use sylva_gen::leaf_cloud::{Amount, CrownShape, Lad, LeafCloud, LeafShape};

use super::{Geometry, Validator};

impl Validator<'_> {
    pub(super) fn leaf_cloud(
        &mut self,
        key: &str,
        lc: &crate::schema::LeafCloudDef,
        material: u32,
    ) -> Option<Geometry> {
        let mut ok = true;
        for (i, v) in lc.offset.iter().enumerate() {
            ok &= self.length(&format!("{key}.offset[{i}]"), *v);
        }
        let given = [lc.lai.is_some(), lc.count.is_some(), lc.file.is_some()]
            .iter()
            .filter(|&&b| b)
            .count();
        if given != 1 {
            self.err(
                key,
                format!("give exactly one of `lai`, `count` or `file` ({given} given)"),
            );
            return None;
        }
        if let Some(f) = &lc.file {
            let path = self.existing_file(&format!("{key}.file"), f)?;
            return ok.then_some(Geometry::LeafFile {
                path,
                offset: lc.offset,
                material,
            });
        }
        let amount = if let Some(lai) = lc.lai {
            ok &= self.positive(&format!("{key}.lai"), lai);
            Amount::Lai(lai)
        } else {
            let n = lc.count.expect("one of three is given");
            if n == 0 {
                self.err(&format!("{key}.count"), "must be at least 1");
                ok = false;
            }
            Amount::Count(n)
        };
        let shape = match &lc.shape {
            Some(s) => self.shape(&format!("{key}.shape"), s),
            None => {
                self.err(key, "missing field `shape` (needed with `lai` or `count`)");
                None
            }
        };
        let leaf = match &lc.leaf {
            Some(l) => {
                let (leaf, lad_ok) = self.leaf(&format!("{key}.leaf"), l);
                ok &= lad_ok;
                leaf
            }
            None => {
                self.err(key, "missing field `leaf` (needed with `lai` or `count`)");
                None
            }
        };
        let (shape, (leaf, lad)) = (shape?, leaf?);
        ok.then_some(Geometry::LeafCloud(LeafCloud {
            shape,
            offset: lc.offset,
            leaf,
            lad,
            amount,
            material,
        }))
    }

    /// The leaf shape and LAD of `leaf` at `lkey`; the flag is false when the LAD is invalid.
    pub(super) fn leaf(&mut self, lkey: &str, l: &LeafDef) -> (Option<(LeafShape, Lad)>, bool) {
        let mut ok = true;
        let shape = match l.shape {
            LeafShapeKind::Disc => {
                if l.size.is_some() {
                    self.err(
                        &format!("{lkey}.size"),
                        "a disc leaf takes `radius`, not `size`",
                    );
                }
                match l.radius {
                    Some(r) if self.leaf_size(&format!("{lkey}.radius"), r) => {
                        Some(LeafShape::Disc { radius: r })
                    }
                    Some(_) => None,
                    None => {
                        self.err(lkey, "missing field `radius` (disc leaves)");
                        None
                    }
                }
            }
            LeafShapeKind::Square => {
                if l.radius.is_some() {
                    self.err(
                        &format!("{lkey}.radius"),
                        "a square leaf takes `size`, not `radius`",
                    );
                }
                match l.size {
                    Some(s) if self.leaf_size(&format!("{lkey}.size"), s) => {
                        Some(LeafShape::Square { size: s })
                    }
                    Some(_) => None,
                    None => {
                        self.err(lkey, "missing field `size` (square leaves)");
                        None
                    }
                }
            }
        };
        let lad = match l.lad {
            LadDef::Spherical => Lad::Spherical,
            LadDef::Planophile => Lad::Planophile,
            LadDef::Erectophile => Lad::Erectophile,
            LadDef::Uniform => Lad::Uniform,
            LadDef::Horizontal => Lad::Horizontal,
            LadDef::Vertical => Lad::Vertical,
            LadDef::MeanInclination(m) => {
                let p = format!("{lkey}.lad.mean_inclination");
                if self.finite(&p, m) && !(m > 0.0 && m < 90.0) {
                    self.err(&p, format!("must be in (0, 90), not {m}"));
                    ok = false;
                }
                Lad::MeanInclination(m)
            }
        };
        (shape.map(|s| (s, lad)), ok)
    }

    pub(crate) fn shape(&mut self, key: &str, s: &ShapeDef) -> Option<CrownShape> {
        let ok = match *s {
            ShapeDef::Box { size } => (0..3)
                .map(|i| self.size(&format!("{key}.box.size[{i}]"), size[i]))
                .fold(true, |a, b| a & b),
            ShapeDef::Sphere { radius } => self.size(&format!("{key}.sphere.radius"), radius),
            ShapeDef::Ellipsoid { radii } => (0..3)
                .map(|i| self.size(&format!("{key}.ellipsoid.radii[{i}]"), radii[i]))
                .fold(true, |a, b| a & b),
            ShapeDef::Cylinder { radius, height } => {
                self.size(&format!("{key}.cylinder.radius"), radius)
                    & self.size(&format!("{key}.cylinder.height"), height)
            }
            ShapeDef::Cone { radius, height } => {
                self.size(&format!("{key}.cone.radius"), radius)
                    & self.size(&format!("{key}.cone.height"), height)
            }
        };
        ok.then_some(match *s {
            ShapeDef::Box { size } => CrownShape::Box { size },
            ShapeDef::Sphere { radius } => CrownShape::Sphere { radius },
            ShapeDef::Ellipsoid { radii } => CrownShape::Ellipsoid { radii },
            ShapeDef::Cylinder { radius, height } => CrownShape::Cylinder { radius, height },
            ShapeDef::Cone { radius, height } => CrownShape::Cone { radius, height },
        })
    }
}
