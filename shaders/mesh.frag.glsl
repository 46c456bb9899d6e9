#version 430 core
// Fragment stage of the mesh geometry (GL backend): the camera-frame depth of the polygon at
// this pixel centre (perspective-correct interpolation of Z is exact on a plane); the
// hardware depth test keeps the nearest.

in float vZ;
layout(location = 0) out float outDepth;

void main() { outDepth = vZ; }
