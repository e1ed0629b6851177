// The target of the broken include in ../motion/pose.h.
#pragma once
