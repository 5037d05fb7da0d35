// Ken Perlin's reference improved noise, twin of src/kernels/perlin2002.rs.

var<private> PATINA_PERM: array<u32, 256> = array<u32, 256>(
    151u, 160u, 137u, 91u, 90u, 15u, 131u, 13u, 201u, 95u, 96u, 53u, 194u, 233u, 7u, 225u,
    140u, 36u, 103u, 30u, 69u, 142u, 8u, 99u, 37u, 240u, 21u, 10u, 23u, 190u, 6u, 148u,
    247u, 120u, 234u, 75u, 0u, 26u, 197u, 62u, 94u, 252u, 219u, 203u, 117u, 35u, 11u, 32u,
    57u, 177u, 33u, 88u, 237u, 149u, 56u, 87u, 174u, 20u, 125u, 136u, 171u, 168u, 68u, 175u,
    74u, 165u, 71u, 134u, 139u, 48u, 27u, 166u, 77u, 146u, 158u, 231u, 83u, 111u, 229u, 122u,
    60u, 211u, 133u, 230u, 220u, 105u, 92u, 41u, 55u, 46u, 245u, 40u, 244u, 102u, 143u, 54u,
    65u, 25u, 63u, 161u, 1u, 216u, 80u, 73u, 209u, 76u, 132u, 187u, 208u, 89u, 18u, 169u,
    200u, 196u, 135u, 130u, 116u, 188u, 159u, 86u, 164u, 100u, 109u, 198u, 173u, 186u, 3u, 64u,
    52u, 217u, 226u, 250u, 124u, 123u, 5u, 202u, 38u, 147u, 118u, 126u, 255u, 82u, 85u, 212u,
    207u, 206u, 59u, 227u, 47u, 16u, 58u, 17u, 182u, 189u, 28u, 42u, 223u, 183u, 170u, 213u,
    119u, 248u, 152u, 2u, 44u, 154u, 163u, 70u, 221u, 153u, 101u, 155u, 167u, 43u, 172u, 9u,
    129u, 22u, 39u, 253u, 19u, 98u, 108u, 110u, 79u, 113u, 224u, 232u, 178u, 185u, 112u, 104u,
    218u, 246u, 97u, 228u, 251u, 34u, 242u, 193u, 238u, 210u, 144u, 12u, 191u, 179u, 162u, 241u,
    81u, 51u, 145u, 235u, 249u, 14u, 239u, 107u, 49u, 192u, 214u, 31u, 181u, 199u, 106u, 157u,
    184u, 84u, 204u, 176u, 115u, 121u, 50u, 45u, 127u, 4u, 150u, 254u, 138u, 236u, 205u, 93u,
    222u, 114u, 67u, 29u, 24u, 72u, 243u, 141u, 128u, 195u, 78u, 66u, 215u, 61u, 156u, 180u,
);

fn patina_perm(i: i32) -> i32 {
    return i32(PATINA_PERM[u32(i & 255)]);
}

fn patina_pg(h: i32, x: f32, y: f32, z: f32) -> f32 {
    return patina_grad3(u32(patina_perm(h)), x, y, z);
}

fn patina_perlin2002(x0: f32, y0: f32, z0: f32, offset: vec3<i32>) -> f32 {
    let fx = patina_floor_i(x0);
    let fy = patina_floor_i(y0);
    let fz = patina_floor_i(z0);
    let cx = (fx + offset.x) & 255;
    let cy = (fy + offset.y) & 255;
    let cz = (fz + offset.z) & 255;
    let x = x0 - f32(fx);
    let y = y0 - f32(fy);
    let z = z0 - f32(fz);
    let u = patina_smooth(1u, x);
    let v = patina_smooth(1u, y);
    let w = patina_smooth(1u, z);
    let a = patina_perm(cx) + cy;
    let aa = patina_perm(a) + cz;
    let ab = patina_perm(a + 1) + cz;
    let b = patina_perm(cx + 1) + cy;
    let ba = patina_perm(b) + cz;
    let bb = patina_perm(b + 1) + cz;
    return patina_lerp(
        patina_lerp(
            patina_lerp(patina_pg(aa, x, y, z), patina_pg(ba, x - 1.0, y, z), u),
            patina_lerp(patina_pg(ab, x, y - 1.0, z), patina_pg(bb, x - 1.0, y - 1.0, z), u),
            v,
        ),
        patina_lerp(
            patina_lerp(patina_pg(aa + 1, x, y, z - 1.0), patina_pg(ba + 1, x - 1.0, y, z - 1.0), u),
            patina_lerp(patina_pg(ab + 1, x, y - 1.0, z - 1.0), patina_pg(bb + 1, x - 1.0, y - 1.0, z - 1.0), u),
            v,
        ),
        w,
    );
}

fn patina_perlin_seed_offset(seed: u32) -> vec3<i32> {
    if (seed == 0u) {
        return vec3<i32>(0, 0, 0);
    }
    let h = patina_seed_hash(seed);
    return vec3<i32>(i32(patina_rehash(h, 0u) & 255u), i32(patina_rehash(h, 1u) & 255u), i32(patina_rehash(h, 2u) & 255u));
}
