// Failure injection, for the tests of error paths that real input cannot reach on demand: an
// exception of a library or the allocator inside parallel work. With the environment variable
// TALKHEAD_FAILPOINT=NAME, failpoint("NAME") throws std::runtime_error("injected failure at
// NAME"); with TALKHEAD_FAILPOINT=NAME:oom it throws std::bad_alloc. Unset, as in every normal
// run, failpoint() compares against a value read once and does nothing.
//
// The points: "prepare" (a sentence's features and labels), "fit" (a sentence's AAM fit),
// "state-model" (one state's SGPDM), "method" (a trained method, e.g. a network).
#pragma once

namespace talkhead {

void failpoint(const char* name);

}  // namespace talkhead
