// radatlas: umbrella header. The pipeline, in order:
//   importScene -> prepareMesh -> buildAtlas -> solveRadiosity -> bakeLightmaps -> write* / renderPreview
// and bakeScene (bake.h), which runs them all and writes / reads the bake directory.
#pragma once
#include "radatlas/common.h"
#include "radatlas/scene.h"
#include "radatlas/io.h"
#include "radatlas/mesh.h"
#include "radatlas/gpu.h"
#include "radatlas/atlas.h"
#include "radatlas/radiosity.h"
#include "radatlas/lightmap.h"
#include "radatlas/export.h"
#include "radatlas/render.h"
#include "radatlas/bake.h"
