// darken.frag.glsl: the pass after the blob shadows, blended as
// colour * destination alpha, alpha = 1: applies the shadows and leaves the
// image opaque again.
out vec4 frag_color;

void main() { frag_color = vec4(1.0); }
