// Runs a wasm32-wasip1 binary (a test harness built by cargo) under Node's WASI, as cargo's
// runner for that target: `node scripts/wasi-run.mjs FILE.wasm ARGS…`. The process exits with
// the program's status. The working directory is preopened, so tests that read files relative to
// it work as natively.
import { readFile } from "node:fs/promises";
import { WASI } from "node:wasi";
import { argv, env, exit } from "node:process";

const [file, ...args] = argv.slice(2);
const wasi = new WASI({ version: "preview1", args: [file, ...args], env, preopens: { ".": "." } });
const module = await WebAssembly.compile(await readFile(file));
const instance = await WebAssembly.instantiate(module, wasi.getImportObject());
exit(wasi.start(instance));
