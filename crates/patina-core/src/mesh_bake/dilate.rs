//! Spreading maps past their uv islands' edges, so that filtering and mip levels read the
//! island's own values instead of the empty space around it.

use super::raster::Coverage;
use std::collections::VecDeque;

/// `values` (`comps` per texel) with each uncovered texel within `margin` steps (eight
/// neighbours) of an island given the value of the island texel nearest in those steps
/// (the first reached, in texel order on ties). Texels further away keep their value.
pub fn dilate(coverage: &Coverage, mut values: Vec<f32>, comps: usize, margin: u32) -> Vec<f32> {
    if margin == 0 {
        return values;
    }
    let size = coverage.size;
    let mut steps = vec![u32::MAX; size * size];
    let mut queue = VecDeque::new();
    for t in &coverage.texels {
        steps[t.pixel as usize] = 0;
    }
    // In texel order, so that ties go the same way whatever order triangles were drawn in.
    queue.extend((0..size * size).filter(|&p| steps[p] == 0));
    while let Some(p) = queue.pop_front() {
        let step = steps[p] + 1;
        if step > margin {
            continue;
        }
        let (x, y) = ((p % size) as isize, (p / size) as isize);
        for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (1, -1), (-1, 1), (1, 1)] {
            let (nx, ny) = (x + dx, y + dy);
            if nx < 0 || ny < 0 || nx >= size as isize || ny >= size as isize {
                continue;
            }
            let q = ny as usize * size + nx as usize;
            if steps[q] != u32::MAX {
                continue;
            }
            steps[q] = step;
            values.copy_within(p * comps..(p + 1) * comps, q * comps);
            queue.push_back(q);
        }
    }
    values
}
