// Unlit, per-vertex-coloured geometry: the ground, grid and field boundary, sensing radii,
// altitude drop lines, trails (line lists) and the beam ribbons (alpha-blended triangles).
// Distance fog as in mesh.wgsl.

struct Globals {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light: vec4<f32>,
    params: vec4<f32>,
    fog_color: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) world: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = g.view_proj * vec4<f32>(v.position, 1.0);
    out.color = v.color;
    out.world = v.position;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let d = distance(in.world, g.eye.xyz);
    let fog = clamp((d - g.params.x) / max(g.params.y - g.params.x, 1.0), 0.0, 0.6);
    return vec4<f32>(mix(in.color.rgb, g.fog_color.rgb, fog), in.color.a);
}
