// GLSL of the depth-of-field passes (seed 000 Fig. 6). All radii in pixels.
#pragma once

namespace fovea::render::shaders {

// CoC (Eq. 1): near and far radii stored separately, plus linear depth.
inline const char* const kCoc = R"(#version 330 core
in vec2 uv;
uniform sampler2D u_depth;
uniform float u_near, u_far;   // clip planes
uniform float u_focus;         // d0, metres
uniform float u_scale;         // CoC diameter px = u_scale*|1 - d0/dp|
uniform float u_max_radius;
out vec4 frag;
void main() {
    float z = texture(u_depth, uv).r * 2.0 - 1.0;
    float dp = 2.0 * u_near * u_far / (u_far + u_near - z * (u_far - u_near));
    dp = max(dp, 1e-4);                        // guard dp -> 0
    float r = min(0.5 * u_scale * abs(1.0 - u_focus / dp), u_max_radius);
    frag = vec4(dp < u_focus ? r : 0.0, dp > u_focus ? r : 0.0, dp, 1.0);
}
)";

// CoC pass that also packs colour and the signed blur (far +, near -, in
// pixels, unclamped up to +-1000) into one RGBA16F texture, so each gather tap
// costs one fetch instead of two (colour + CoC).
inline const char* const kCocPacked = R"(#version 330 core
in vec2 uv;
uniform sampler2D u_depth;
uniform sampler2D u_colour;
uniform float u_near, u_far, u_focus, u_scale, u_max_radius;
layout(location = 0) out vec4 frag;
layout(location = 1) out vec4 packed_out;
void main() {
    float z = texture(u_depth, uv).r * 2.0 - 1.0;
    float dp = 2.0 * u_near * u_far / (u_far + u_near - z * (u_far - u_near));
    dp = max(dp, 1e-4);
    float signed_r = clamp(0.5 * u_scale * (1.0 - u_focus / dp), -1000.0, 1000.0);
    float r = min(abs(signed_r), u_max_radius);
    frag = vec4(dp < u_focus ? r : 0.0, dp > u_focus ? r : 0.0, dp, 1.0);
    packed_out = vec4(texelFetch(u_colour, ivec2(gl_FragCoord.xy), 0).rgb, signed_r);
}
)";

// Tile max: per tile, max near radius and max total radius.
inline const char* const kTileMax = R"(#version 330 core
uniform sampler2D u_coc;
uniform int u_tile;
out vec4 frag;
void main() {
    ivec2 size = textureSize(u_coc, 0);
    ivec2 base = ivec2(gl_FragCoord.xy) * u_tile;
    float mn = 0.0, mt = 0.0;
    for (int y = 0; y < u_tile; ++y)
        for (int x = 0; x < u_tile; ++x) {
            vec2 c = texelFetch(u_coc, min(base + ivec2(x, y), size - 1), 0).rg;
            mn = max(mn, c.r);
            mt = max(mt, max(c.r, c.g));
        }
    frag = vec4(mn, mt, 0.0, 1.0);
}
)";

// Near CoC downsample by u_factor per axis, keeping the max (Hammon 28-1).
inline const char* const kNearDown = R"(#version 330 core
uniform sampler2D u_coc;
uniform int u_factor;
out vec4 frag;
void main() {
    ivec2 size = textureSize(u_coc, 0);
    ivec2 base = ivec2(gl_FragCoord.xy) * u_factor;
    float m = 0.0;
    for (int y = 0; y < u_factor; ++y)
        for (int x = 0; x < u_factor; ++x)
            m = max(m, texelFetch(u_coc, min(base + ivec2(x, y), size - 1), 0).r);
    frag = vec4(m, 0.0, 0.0, 1.0);
}
)";

// Separable Gaussian of the low-resolution near CoC.
inline const char* const kBlur1d = R"(#version 330 core
in vec2 uv;
uniform sampler2D u_src;
uniform vec2 u_dir;       // texel step
uniform int u_radius;
uniform float u_sigma;
out vec4 frag;
void main() {
    float s = 0.0, w = 0.0;
    for (int i = -u_radius; i <= u_radius; ++i) {
        float k = exp(-float(i * i) / (2.0 * u_sigma * u_sigma));
        s += k * texture(u_src, uv + u_dir * float(i)).r;
        w += k;
    }
    frag = vec4(s / w, 0.0, 0.0, 1.0);
}
)";

// Final composite: radius = max(extrapolated near (Eq. 2), far), then a
// Poisson-disk gather. A sample in front of the centre counts only if its own
// blur reaches the centre (no sharp foreground leaking onto a blurred
// background); samples at or behind the centre count fully.
inline const char* const kComposite = R"(#version 330 core
uniform sampler2D u_colour;
uniform sampler2D u_coc;
uniform sampler2D u_near_blurred;
uniform int u_use_near;      // 0: near field skipped or plain gather without Eq. 2
uniform int u_tap_count;
uniform vec2 u_taps[71];
uniform float u_max_radius;
uniform int u_early_out;     // 1: in-focus pixels skip the gather (part of tile skipping)
uniform int u_prefilter;     // 1: each tap reads a mip level as wide as the tap spacing
uniform int u_adaptive;      // 1: taps grow with the radius (prefixes of the 71-tap set)
uniform float u_tap_spacing; // adaptive: target distance between taps, px
uniform int u_packed;        // 1: taps read colour + signed blur from one texture
uniform sampler2D u_pack;
uniform float u_focus, u_scale; // packed: to turn the centre depth into a signed blur
uniform float u_tap_len[71];    // packed: |tap|, so a tap's distance is r * u_tap_len[i]
uniform int u_half;             // packed: radii >= u_half_from come from the half-res gather
uniform float u_half_from;
uniform sampler2D u_half_tex;   // rgb + radius (full-res px) at half resolution
out vec4 frag;
// Bilateral upsample of the half-res gather: bilinear weights times a match
// of each texel's radius to this pixel's (tolerance 1 px or 30 %); false when
// no neighbour matches (an edge between blurs), so the caller gathers itself.
bool half_res(vec2 px, float r, out vec3 c) {
    ivec2 hs = textureSize(u_half_tex, 0);
    vec2 hp = 0.5 * px - 0.5;
    ivec2 i0 = ivec2(floor(hp));
    vec2 f = hp - floor(hp);
    float tol = max(1.0, 0.3 * r), wsum = 0.0;
    c = vec3(0.0);
    for (int i = 0; i < 4; ++i) {
        ivec2 o = ivec2(i & 1, i >> 1);
        vec4 t = texelFetch(u_half_tex, clamp(i0 + o, ivec2(0), hs - 1), 0);
        float wb = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        float w = wb * clamp(1.0 - abs(t.a - r) / tol, 0.0, 1.0);
        c += t.rgb * w;
        wsum += w;
    }
    if (wsum < 0.05) return false;
    c /= wsum;
    return true;
}
void main() {
    ivec2 size = textureSize(u_colour, 0);
    vec2 px = gl_FragCoord.xy;
    vec2 uv = px / vec2(size);
    vec4 cc = texelFetch(u_coc, ivec2(px), 0);
    float near_o = cc.r;
    float near = near_o;
    if (u_use_near == 1) {
        float near_b = texture(u_near_blurred, uv).r;
        near = min(2.0 * max(near_o, near_b) - near_o, u_max_radius);
    }
    float r = max(near, cc.g);
    vec3 centre = texelFetch(u_colour, ivec2(px), 0).rgb;
    if (r < 0.5) { // in focus (Bukowski et al.): the same result either way
        if (u_early_out == 1) { frag = vec4(centre, 1.0); return; }
        r = 0.0;
    }
    float zc = cc.b;
    // Tap spacing of N taps over a disk of radius r is r*sqrt(pi/N); reading
    // the mip level of that footprint turns N point taps into a smooth box.
    // Adaptive: keep the tap spacing near u_tap_spacing, from u_tap_count up to 71
    // (the best-candidate taps are progressive: every prefix covers the disk).
    int n = u_tap_count;
    if (u_adaptive == 1) n = clamp(int(ceil(3.14159265 * r * r / (u_tap_spacing * u_tap_spacing))), u_tap_count, 71);
    float lod = u_prefilter == 1 ? max(0.0, log2(r * sqrt(3.14159265 / float(n)))) : 0.0;
    vec3 sum = vec3(0.0);
    float wsum = 0.0;
    if (u_packed == 1) {
        // Signed blur grows with depth, so "the tap lies in front of the
        // centre" (depth < 0.98 zc) is "its signed blur < that of 0.98 zc".
        // Large radii: the half-res gather, blended in over 1 px of radius
        // so the switch leaves no seam.
        float a = u_half == 1 ? clamp(r - u_half_from, 0.0, 1.0) : 0.0;
        vec3 hc = vec3(0.0);
        if (a > 0.0 && !half_res(px, r, hc)) a = 0.0;
        if (a >= 1.0) { frag = vec4(hc, 1.0); return; }
        float front = 0.5 * u_scale * (1.0 - u_focus / (0.98 * zc));
        vec2 inv = 1.0 / vec2(size), base = px * inv, step = r * inv;
        for (int i = 0; i < n; ++i) {
            vec4 t = textureLod(u_pack, base + u_taps[i] * step, 0.0);
            float rs = min(abs(t.a), u_max_radius);
            float w = t.a < front ? clamp(rs - r * u_tap_len[i] + 1.0, 0.0, 1.0) : 1.0;
            sum += t.rgb * w;
            wsum += w;
        }
        frag = vec4(mix(wsum > 0.0 ? sum / wsum : centre, hc, a), 1.0);
        return;
    }
    for (int i = 0; i < n; ++i) {
        vec2 off = u_taps[i] * r;
        vec2 suv = (px + off) / vec2(size);
        vec3 c = textureLod(u_colour, suv, lod).rgb;
        vec4 sc = texture(u_coc, suv);
        float rs = max(sc.r, sc.g);
        float w = sc.b < zc * 0.98 ? clamp(rs - length(off) + 1.0, 0.0, 1.0) : 1.0;
        sum += c * w;
        wsum += w;
    }
    frag = vec4(wsum > 0.0 ? sum / wsum : centre, 1.0);
}
)";

// Copy (tiles that need no blur).
inline const char* const kCopy = R"(#version 330 core
uniform sampler2D u_colour;
out vec4 frag;
void main() { frag = vec4(texelFetch(u_colour, ivec2(gl_FragCoord.xy), 0).rgb, 1.0); }
)";

// Vertex shader for tile quads given directly in NDC.
inline const char* const kTileVs = R"(#version 330 core
layout(location = 0) in vec2 a_ndc;
void main() { gl_Position = vec4(a_ndc, 0.0, 1.0); }
)";

} // namespace fovea::render::shaders
