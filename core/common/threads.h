// Whether this build can start threads: always natively; in wasm only in the threaded build
// (em++ -pthread defines __EMSCRIPTEN_PTHREADS__; see wasm/README.md). Code that splits work over
// std::thread guards it with `#if MF_HAS_THREADS` and runs the same work on one thread otherwise;
// every split in the core gives the same bits on one thread or two.
#pragma once

#if !defined(__EMSCRIPTEN__) || defined(__EMSCRIPTEN_PTHREADS__)
#define MF_HAS_THREADS 1
#else
#define MF_HAS_THREADS 0
#endif
