// The instances per cell and their shift; the loop over them is tile_instances.wgsl.
let columns = $p.columns;
let rows = $p.rows;
let per_cell = 1u;
let offset = $p.offset_random;
