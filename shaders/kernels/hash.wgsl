// Integer hashes, twins of src/kernels/hash.rs.

const PATINA_PRIME_X: u32 = 0x8da6b343u;
const PATINA_PRIME_Y: u32 = 0xd8163841u;
const PATINA_PRIME_Z: u32 = 0xcb1ab31fu;

fn patina_finalize(h0: u32) -> u32 {
    var h = h0;
    h = h ^ (h >> 16u);
    h = h * 0x7feb352du;
    h = h ^ (h >> 15u);
    h = h * 0x846ca68bu;
    h = h ^ (h >> 16u);
    return h;
}

fn patina_lattice(h0: u32) -> u32 {
    let h = h0 * 0x27d4eb2du;
    return h ^ (h >> 15u);
}

fn patina_seed_hash(seed: u32) -> u32 {
    return patina_finalize(seed + 0x9e3779b9u);
}

fn patina_hash3(x: i32, y: i32, z: i32, seed: u32) -> u32 {
    return patina_finalize((bitcast<u32>(x) * PATINA_PRIME_X) ^ (bitcast<u32>(y) * PATINA_PRIME_Y) ^ (bitcast<u32>(z) * PATINA_PRIME_Z) ^ seed);
}

fn patina_hash2(x: i32, y: i32, seed: u32) -> u32 {
    return patina_finalize((bitcast<u32>(x) * PATINA_PRIME_X) ^ (bitcast<u32>(y) * PATINA_PRIME_Y) ^ seed);
}

fn patina_to_unit(h: u32) -> f32 {
    return f32(h >> 8u) * (1.0 / 16777216.0);
}

fn patina_rehash(h: u32, lane: u32) -> u32 {
    return patina_finalize(h ^ (lane * 0x68e31da4u));
}
