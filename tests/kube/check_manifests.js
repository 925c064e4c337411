// Checks Kubernetes manifests offline against Kubernetes' own schemas (kubernetes-models bundles
// them, compiled to validators): node check_manifests.js FILE...
//
// Every object of every YAML document is (1) validated by its model's validate() (required
// fields, enums, types, formats), and (2) walked against the properties its schema declares,
// read from the package's type declarations (.d.ts, generated from the same OpenAPI schemas):
// validate() accepts unknown fields, which Kubernetes drops or rejects (`kubectl apply
// --validate=strict`). Prints one line per problem, "FILE: KIND/NAME: PATH: what", and exits 1
// when there is any; prints "ok N objects" and exits 0 otherwise.
"use strict";
const fs = require("fs");
const path = require("path");
const YAML = require("yaml");

const modelsDir = path.dirname(require.resolve("kubernetes-models/package.json"));
const nodeModules = path.dirname(modelsDir);

// ---- the schemas' properties, from the .d.ts files ----
const fileCache = new Map();
function dts(file) {
  if (!fileCache.has(file)) fileCache.set(file, fs.readFileSync(file, "utf8").replace(/\/\*[\s\S]*?\*\//g, ""));
  return fileCache.get(file);
}
function resolveModule(from, spec) {
  const base = spec.startsWith(".") ? path.resolve(path.dirname(from), spec) : path.join(nodeModules, spec);
  return base + ".d.ts";
}
function imports(file) {
  const map = new Map();
  for (const m of dts(file).matchAll(/import \{([^}]*)\} from "([^"]+)";/g))
    for (const name of m[1].split(",").map((s) => s.trim()).filter(Boolean)) map.set(name, resolveModule(file, m[2]));
  return map;
}
// The type text of a property -> a schema node: {ref: [file, name]}, {array: node}, {map: node}, or null (a leaf).
function typeNode(file, text) {
  text = text.trim();
  let m;
  if ((m = /^Array<(.+)>$/s.exec(text))) return { array: typeNode(file, m[1]) };
  if ((m = /^\{\s*\[key: string\]:\s*(.+?);?\s*\}$/s.exec(text))) return { map: typeNode(file, m[1]) };
  if (/^\w+$/.test(text)) {
    const from = imports(file).get(text);
    if (from) return { ref: [from, text] };
  }
  return null;
}
const ifaceCache = new Map();
// The properties of exported interface (or alias) `name` of `file`: Map prop -> node; null for a
// type alias (Quantity, IntOrString: leaves).
function properties(file, name) {
  const key = file + "#" + name;
  if (ifaceCache.has(key)) return ifaceCache.get(key);
  const text = dts(file);
  let local = name;
  const alias = new RegExp("export \\{[^}]*\\b(\\w+) as " + name + "\\b").exec(text);
  if (alias) local = alias[1];
  const start = new RegExp("export interface " + local + "\\b[^{]*\\{").exec(text);
  let props = null;
  if (start) {
    const body = text.slice(start.index + start[0].length, text.indexOf("\n}", start.index));
    props = new Map();
    for (const m of body.matchAll(/"([^"]+)"\??:\s*(\{[^{}]*\}|[^;]+);/g)) props.set(m[1], typeNode(file, m[2]));
  }
  ifaceCache.set(key, props);
  return props;
}
function walk(value, node, where, problems) {
  if (!node || value === null || typeof value !== "object") return;
  if ("array" in node) {
    if (Array.isArray(value)) value.forEach((v, i) => walk(v, node.array, where + "[" + i + "]", problems));
    return;
  }
  if ("map" in node) {
    for (const [k, v] of Object.entries(value)) walk(v, node.map, where + "." + k, problems);
    return;
  }
  const props = properties(node.ref[0], node.ref[1]);
  if (!props || Array.isArray(value)) return;
  for (const [k, v] of Object.entries(value)) {
    if (!props.has(k)) problems.push(where + "." + k + ": unknown field (not in " + node.ref[1] + ")");
    else walk(v, props.get(k), where + "." + k, problems);
  }
}

// ---- the check ----
function modelOf(object) {
  const group = object.apiVersion === "v1" ? "v1" : object.apiVersion;
  const file = path.join(modelsDir, group, object.kind);
  if (!fs.existsSync(file + ".js")) return null;
  return { Model: require(file)[object.kind], dts: file + ".d.ts", iface: "I" + object.kind };
}

let count = 0;
const problems = [];
for (const file of process.argv.slice(2)) {
  const docs = YAML.parseAllDocuments(fs.readFileSync(file, "utf8"));
  for (const doc of docs) {
    if (doc.errors.length) {
      problems.push(file + ": YAML: " + doc.errors.map((e) => e.message).join("; "));
      continue;
    }
    const object = doc.toJS();
    if (object === null) continue;
    ++count;
    const name = file + ": " + object.kind + "/" + (object.metadata && object.metadata.name);
    const model = object && object.apiVersion && object.kind ? modelOf(object) : null;
    if (!model) {
      problems.push(name + ": no schema for apiVersion " + object.apiVersion + " kind " + object.kind);
      continue;
    }
    try {
      new model.Model(object).validate();
    } catch (e) {
      problems.push(name + ": " + (e.errors ? e.errors.map((x) => x.instancePath + " " + x.message).join("; ") : e.message));
    }
    const found = [];
    walk(object, { ref: [model.dts, model.iface] }, "", found);
    for (const f of found) problems.push(name + ": " + f);
  }
}
for (const p of problems) console.log(p);
if (problems.length) process.exit(1);
console.log("ok " + count + " objects");
