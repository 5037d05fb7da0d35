//! Every node's thumbnail in a few shared textures (pages of a grid of cells), so that the
//! canvas draws all of them in one draw call a page instead of one a node: on a software
//! adapter each draw call costs tens of microseconds before its first pixel.

use crate::graph::NodeId;
use egui::{Pos2, Rect, TextureHandle, TextureId, TextureOptions};
use std::collections::BTreeMap;

/// Cells on a page's side: a page holds `CELLS * CELLS` thumbnails.
const CELLS: usize = 16;

/// The thumbnails of the nodes on the canvas.
pub struct Thumbnails {
    /// Side of a thumbnail (and of a cell), in pixels.
    side: usize,
    pages: Vec<TextureHandle>,
    /// Where each node's thumbnail is: its cell's number (page-major).
    cells: BTreeMap<NodeId, usize>,
    /// Cells given back by deleted nodes, reused before a new page opens.
    free: Vec<usize>,
}

impl Thumbnails {
    /// No thumbnails yet, each `side` pixels square.
    pub fn new(side: u32) -> Thumbnails {
        Thumbnails { side: side as usize, pages: Vec::new(), cells: BTreeMap::new(), free: Vec::new() }
    }

    /// Puts `image` (of the thumbnails' side) as node `id`'s thumbnail.
    pub fn set(&mut self, ctx: &egui::Context, id: &NodeId, image: egui::ColorImage) {
        if image.size != [self.side, self.side] {
            return;
        }
        let cell = match self.cells.get(id) {
            Some(c) => *c,
            None => {
                let c = self.free.pop().unwrap_or(self.cells.len());
                self.cells.insert(id.clone(), c);
                c
            }
        };
        let (page, x, y) = self.place(cell);
        while self.pages.len() <= page {
            let side = self.side * CELLS;
            let blank = egui::ColorImage::filled([side, side], egui::Color32::TRANSPARENT);
            let name = format!("thumbnails-{}", self.pages.len());
            self.pages.push(ctx.load_texture(name, blank, TextureOptions::LINEAR));
        }
        self.pages[page].set_partial([x * self.side, y * self.side], image, TextureOptions::LINEAR);
    }

    /// Node `id`'s thumbnail: its page's texture and where it is on the page (in uv).
    pub fn get(&self, id: &str) -> Option<(TextureId, Rect)> {
        let (page, x, y) = self.place(*self.cells.get(id)?);
        let texture = self.pages.get(page)?.id();
        // Half a texel in from the cell's edges: filtering never reads the next cell.
        let (cell, half) = (1.0 / CELLS as f32, 0.5 / (self.side * CELLS) as f32);
        let min = Pos2::new(x as f32 * cell + half, y as f32 * cell + half);
        Some((texture, Rect::from_min_max(min, min + egui::Vec2::splat(cell - 2.0 * half))))
    }

    /// Forgets the thumbnails of the nodes `keep` refuses (their cells are reused).
    pub fn retain(&mut self, keep: impl Fn(&NodeId) -> bool) {
        let free = &mut self.free;
        self.cells.retain(|id, cell| {
            let kept = keep(id);
            if !kept {
                free.push(*cell);
            }
            kept
        });
    }

    /// Forgets every thumbnail (the pages stay, to be drawn over).
    pub fn clear(&mut self) {
        self.retain(|_| false);
    }

    /// The page of `cell`, and its column and row there.
    fn place(&self, cell: usize) -> (usize, usize, usize) {
        let (page, at) = (cell / (CELLS * CELLS), cell % (CELLS * CELLS));
        (page, at % CELLS, at / CELLS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(side: usize, level: u8) -> egui::ColorImage {
        egui::ColorImage::filled([side, side], egui::Color32::from_gray(level))
    }

    #[test]
    fn cells_are_reused_and_pages_open_only_when_full() {
        let ctx = egui::Context::default();
        let mut t = Thumbnails::new(8);
        let ids: Vec<NodeId> = (0..CELLS * CELLS + 1).map(|k| format!("n{k}")).collect();
        for id in &ids {
            t.set(&ctx, id, image(8, 1));
        }
        assert_eq!(t.pages.len(), 2, "one page holds {} thumbnails", CELLS * CELLS);
        let last = t.get(&ids[CELLS * CELLS]).unwrap();
        assert_ne!(last.0, t.get(&ids[0]).unwrap().0, "the last one is on the second page");
        // Every thumbnail of a page has a cell of its own.
        let mut seen: Vec<Rect> = Vec::new();
        for id in &ids[..CELLS * CELLS] {
            let (_, uv) = t.get(id).unwrap();
            assert!(seen.iter().all(|r| !r.intersects(uv)), "`{id}` shares a cell");
            assert!(Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)).contains_rect(uv));
            seen.push(uv);
        }
        // A deleted node's cell goes to the next new node, on the first page.
        let freed = t.get(&ids[3]).unwrap();
        t.retain(|id| id != &ids[3]);
        assert!(t.get(&ids[3]).is_none());
        t.set(&ctx, &"new".to_string(), image(8, 2));
        assert_eq!(t.get("new"), Some(freed));
        assert_eq!(t.pages.len(), 2);
    }

    #[test]
    fn a_cell_is_inset_half_a_texel_and_a_wrong_size_is_refused() {
        let ctx = egui::Context::default();
        let mut t = Thumbnails::new(64);
        t.set(&ctx, &"a".to_string(), image(64, 9));
        let (_, uv) = t.get("a").unwrap();
        let texel = 1.0 / (64 * CELLS) as f32;
        assert!((uv.min.x - 0.5 * texel).abs() < 1e-7 && (uv.width() - 63.0 * texel).abs() < 1e-6);
        t.set(&ctx, &"b".to_string(), image(32, 9));
        assert!(t.get("b").is_none(), "a thumbnail of another size has no cell");
        t.clear();
        assert!(t.get("a").is_none());
    }
}
