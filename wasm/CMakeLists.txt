# wasm module: embind bindings over runPipeline (see wasm/README.md). Filled in by the wasm stage.
