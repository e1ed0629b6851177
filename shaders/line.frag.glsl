// line.frag.glsl: a trail in one colour.
uniform vec3 u_color;

out vec4 frag_color;

void main() { frag_color = vec4(to_srgb(u_color), 1.0); }
