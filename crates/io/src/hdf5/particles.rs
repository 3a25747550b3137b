//! `particles.h5` (stage `generate`): the particle set.

use std::path::Path;

use super::helpers::*;
use super::{atomic_write, FileMeta, STAGE_GENERATE};
use crate::error::{Error, Result};
use mpscreep_core::kernel::Lattice;
use mpscreep_core::particles::{Kind, ParticleSet};

pub(super) fn lattice_name(l: Lattice) -> &'static str {
    match l {
        Lattice::Square => "square",
        Lattice::Hex => "hex",
    }
}

/// Writes `particles.h5` (stage `generate`).
pub fn write_particles(path: &Path, meta: &FileMeta, p: &ParticleSet) -> Result<()> {
    check_stage(path, meta, STAGE_GENERATE)?;
    let n = p.len();
    let lens = [
        ("volume", p.volume.len()),
        ("groups", p.groups.len()),
        ("kind", p.kind.len()),
        ("partner", p.partner.len()),
        ("reflection", p.reflection.len()),
        ("roller", p.roller.len()),
        ("normal", p.normal.len()),
    ];
    if let Some((name, m)) = lens.iter().find(|(_, m)| *m != n) {
        return Err(Error::io(path, format!("cannot write particles: {name} has {m} entries for {n} particles")));
    }
    if p.group_names.len() > 32 {
        return Err(Error::io(path, format!("cannot write particles: {} groups, at most 32 fit the u32 bitmask", p.group_names.len())));
    }
    let kind: Vec<u8> = p.kind.iter().map(|k| *k as u8).collect();
    atomic_write(path, |f| {
        put_meta(f, meta, STAGE_GENERATE)?;
        let g = f.create_group("particles")?;
        put_f64(&g, "spacing", p.spacing)?;
        put_str(&g, "lattice", lattice_name(p.lattice))?;
        put_ds(&g, "position", p.position.as_flattened(), &[2], "m")?;
        put_ds(&g, "volume", &p.volume, &[], "m^3")?;
        let groups = put_ds(&g, "groups", &p.groups, &[], "1")?;
        put_strs(&groups, "group_names", &p.group_names)?;
        put_ds(&g, "kind", &kind, &[], "1")?;
        put_ds(&g, "partner", &p.partner, &[], "1")?;
        put_ds(&g, "reflection", p.reflection.as_flattened().as_flattened(), &[2, 2], "1")?;
        put_ds(&g, "roller", p.roller.as_flattened(), &[2], "1")?;
        put_ds(&g, "normal", p.normal.as_flattened(), &[2], "1")?;
        Ok(())
    })
}

/// Reads `particles.h5`.
pub fn read_particles(path: &Path) -> Result<(FileMeta, ParticleSet)> {
    let (r, meta) = H5In::open(path, STAGE_GENERATE, false)?;
    let g = r.group("particles")?;
    let spacing: f64 = attr_num(path, &g, "/particles", "spacing")?;
    let lattice = match attr_str(path, &g, "/particles", "lattice")?.as_str() {
        "square" => Lattice::Square,
        "hex" => Lattice::Hex,
        other => return Err(r.input(format!("/particles attribute `lattice` is {other:?}, expected \"square\" or \"hex\""))),
    };
    let (n, position) = r.read::<f64>("particles/position", &[2])?;
    let (nv, volume) = r.read::<f64>("particles/volume", &[])?;
    let (gds, ng) = r.checked::<u32>("particles/groups", &[])?;
    let groups = r.read_all(&gds, "particles/groups")?;
    let group_names = attr_strs(path, &gds, "/particles/groups", "group_names")?;
    let (nk, kind) = r.read::<u8>("particles/kind", &[])?;
    let (np, partner) = r.read::<u32>("particles/partner", &[])?;
    let (nr, reflection) = r.read::<f64>("particles/reflection", &[2, 2])?;
    let (nro, roller) = r.read::<f64>("particles/roller", &[2])?;
    // `normal` came with boundary-conforming particles; files written before it have none.
    let (nno, normal) =
        if r.file.link_exists("particles/normal") { r.read::<f64>("particles/normal", &[2])? } else { (n, vec![0.0; 2 * n]) };
    r.rows_match(&[
        ("particles/normal", nno),
        ("particles/position", n),
        ("particles/volume", nv),
        ("particles/groups", ng),
        ("particles/kind", nk),
        ("particles/partner", np),
        ("particles/reflection", nr),
        ("particles/roller", nro),
    ])?;
    let kind = kind
        .iter()
        .enumerate()
        .map(|(i, &k)| Kind::from_u8(k).ok_or_else(|| r.input(format!("/particles/kind[{i}] = {k}, expected 0, 1 or 2"))))
        .collect::<Result<Vec<_>>>()?;
    if let Some((i, j)) = partner.iter().enumerate().find(|(_, &j)| j as usize >= n) {
        return Err(r.input(format!("/particles/partner[{i}] = {j} is not a particle index (N = {n})")));
    }
    let p = ParticleSet {
        position: to_vec2(&position),
        volume,
        groups,
        group_names,
        kind,
        partner,
        reflection: to_mat2(&reflection),
        roller: to_vec2(&roller),
        normal: to_vec2(&normal),
        spacing,
        lattice,
    };
    Ok((meta, p))
}
