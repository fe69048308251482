// The public API of the avhmm core, for embedders (examples/wav_to_faps.cc):
//   load_model(json, blob)                 a model from its file bytes (model/model.h)
//   lip_sync_offline(model, samples, …)    a whole recording → visual parameters, marks, FAPs
//   LipSyncEngine::Create(model, rate)     the same live, block by block, after a fixed latency
//   FapValues, supported_faps(), find_fap  the MPEG-4 FAPs those give (fap/)
//   faps_to_blendshapes, faps_to_visemes   FAPs → ARKit blendshape / Oculus viseme weights
// Every fallible call returns a Result/Status whose message names the input and what was
// expected; nothing throws. Other headers are the building blocks these use.
#pragma once

#include "avhmm/common/result.h"
#include "avhmm/engine/lip_sync_engine.h"
#include "avhmm/engine/offline_lip_sync.h"
#include "avhmm/fap/blendshapes.h"
#include "avhmm/fap/fap_table.h"
#include "avhmm/fap/fap_values.h"
#include "avhmm/fap/visemes.h"
#include "avhmm/model/model.h"
#include "avhmm/version.h"
