// Buffer access for the TBB backend: plain loads from host memory.
#pragma once

#define oct_fetch(kg, buffer, index) ((kg)->buffer[(index)])
