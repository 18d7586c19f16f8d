/* Layout stand-in for asmjit on ARM: see x86.h beside this file. */
#include "x86.h"
