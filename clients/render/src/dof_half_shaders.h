// GLSL of the half-resolution gather for large blurs (DofSettings::half_res).
// A blur of radius r >= half_from px varies slowly across the image (its
// result has no detail finer than ~r/2), so it need not be computed at every
// pixel: it is gathered at a quarter of the pixels (half resolution) with the
// same taps as at full resolution (same spacing, reading the full-resolution
// packed colour + signed blur), and the full-resolution composite upsamples it
// bilaterally (only half-res texels whose radius matches the pixel's count),
// so sharp pixels next to blurred ones never take the blurred colour.
// (A 2x2-prefiltered half-res source with a quarter of the taps was 3x
// cheaper again but blurred visibly more: +25 % FLIP on room_near.)
#pragma once

namespace fovea::render::shaders {

// Half-resolution gather: radius and centre depth are the means over the
// texel's 2x2 full-resolution pixels (Eq. 2 applied per pixel as in the
// composite); the disk is centred on the block's corner. Writes rgb and, in
// alpha, the radius in full-resolution px (for the bilateral upsample).
inline const char* const kHalfGather = R"(#version 330 core
uniform sampler2D u_coc;          // full res: near r, far r, linear depth
uniform sampler2D u_near_blurred; // low-res blurred near CoC (Eq. 2)
uniform sampler2D u_pack;         // full res: colour, signed blur
uniform int u_use_near;
uniform float u_max_radius, u_focus, u_scale, u_tap_spacing;
uniform float u_half_from;        // the composite reads texels of radius >= this (within 30 %)
uniform int u_tap_count;
uniform vec2 u_taps[71];
uniform float u_tap_len[71];
out vec4 frag;
float radius_at(ivec2 p, vec2 full, out float z) {
    vec4 cc = texelFetch(u_coc, p, 0);
    float near = cc.r;
    if (u_use_near == 1)
        near = min(2.0 * max(cc.r, texture(u_near_blurred, (vec2(p) + 0.5) / full).r) - cc.r, u_max_radius);
    z = cc.b;
    return max(near, cc.g);
}
void main() {
    ivec2 fs = textureSize(u_coc, 0);
    vec2 full = vec2(fs);
    ivec2 b = ivec2(gl_FragCoord.xy) * 2;
    float r = 0.0, zc = 0.0, z;
    for (int i = 0; i < 4; ++i) {
        r += radius_at(min(b + ivec2(i & 1, i >> 1), fs - 1), full, z);
        zc += z;
    }
    r *= 0.25;
    zc *= 0.25;
    // Too small for any pixel that reads the half-res image to match it.
    if (r < 0.5 * u_half_from) { frag = vec4(0.0, 0.0, 0.0, r); return; }
    int n = clamp(int(ceil(3.14159265 * r * r / (u_tap_spacing * u_tap_spacing))), u_tap_count, 71);
    // The bilinear upsample from a 2-px grid adds a tent of variance 2/3 px^2
    // per axis; a disk of radius r has r^2/4. Gathering a disk of radius
    // sqrt(r^2 - 8/3) keeps the second moment of the result that of radius r.
    float rg = sqrt(max(r * r - 8.0 / 3.0, 0.25 * r * r));
    vec2 base = 2.0 * gl_FragCoord.xy / full, step = rg / full;
    float front = 0.5 * u_scale * (1.0 - u_focus / (0.98 * zc));
    vec3 sum = vec3(0.0);
    float wsum = 0.0;
    for (int i = 0; i < n; ++i) {
        vec4 t = textureLod(u_pack, base + u_taps[i] * step, 0.0);
        float rs = min(abs(t.a), u_max_radius);
        float w = t.a < front ? clamp(rs - rg * u_tap_len[i] + 1.0, 0.0, 1.0) : 1.0;
        sum += t.rgb * w;
        wsum += w;
    }
    vec3 c = wsum > 0.0 ? sum / wsum : textureLod(u_pack, base, 0.0).rgb;
    frag = vec4(c, r);
}
)";

} // namespace fovea::render::shaders
