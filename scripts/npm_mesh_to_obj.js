// Converts an npm mesh package ({positions, cells} as module.exports) to a Wavefront OBJ file.
// usage: node npm_mesh_to_obj.js PACKAGE_DIR OUT.obj
const fs = require('fs');
const path = require('path');
const mesh = require(path.resolve(process.argv[2]));
const lines = [`# converted from npm package ${path.basename(process.argv[2])}`];
for (const p of mesh.positions) lines.push(`v ${p[0]} ${p[1]} ${p[2]}`);
for (const c of mesh.cells) lines.push(`f ${c[0] + 1} ${c[1] + 1} ${c[2] + 1}`);
fs.writeFileSync(process.argv[3], lines.join('\n') + '\n');
console.log(`${process.argv[3]}: ${mesh.positions.length} vertices, ${mesh.cells.length} triangles`);
