#pragma once
// The images the renderer returns and its textures read come from the image library; renderer
// sources include them under this name too.

#include "molten/image/image.h"
