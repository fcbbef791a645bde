// Instanced, lit meshes: UAVs (low-poly multirotors), targets and the base station.
// Lambert light from `g.light` plus a sky term, a brightness cue that grows with altitude, and
// distance fog towards the background colour. Colours are in gamma space (the target is Rgba8Unorm).

struct Globals {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light: vec4<f32>,
    // x: fog start (m), y: fog end (m), z: top altitude of the field (m), w: unused
    params: vec4<f32>,
    fog_color: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) i_position: vec3<f32>,
    @location(3) i_scale: f32,
    @location(4) i_color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
    @location(2) world: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    let world = v.i_position + v.position * v.i_scale;
    out.clip = g.view_proj * vec4<f32>(world, 1.0);
    out.normal = v.normal;
    out.color = v.i_color;
    out.world = world;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let l = normalize(g.light.xyz);
    let diffuse = max(dot(n, l), 0.0);
    let sky = 0.5 + 0.5 * n.z;
    var c = in.color.rgb * (0.30 * sky + 0.80 * diffuse + 0.10);
    let alt = clamp(in.world.z / max(g.params.z, 1.0), 0.0, 1.0);
    c = c * (0.75 + 0.35 * alt);
    let d = distance(in.world, g.eye.xyz);
    let fog = clamp((d - g.params.x) / max(g.params.y - g.params.x, 1.0), 0.0, 0.6);
    return vec4<f32>(mix(c, g.fog_color.rgb, fog), in.color.a);
}
