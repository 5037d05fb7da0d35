// The instances per cell and their shift; the loop over them is tile_instances.wgsl.
let columns = $p.columns;
let rows = $p.rows;
let per_cell = u32(max($p.count, 1));
let offset = 1.0 + $p.offset_random;
