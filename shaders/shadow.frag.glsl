// shadow.frag.glsl: the shadow pass writes depth only.
void main() {}
