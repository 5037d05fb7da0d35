//! The 2D preview: the texture (or the selected node) repeated 1 x 1, 2 x 2 or 3 x 3, zoomed
//! and panned, its texels drawn as squares once each covers more than a screen pixel; the
//! texel under the pointer read out (every channel, as computed and as the 8-bit level
//! shown); and a histogram of what is shown, with its minimum, maximum and mean.

use crate::editor::render::Values;

/// Bins of the histogram across [0, 1].
pub const BINS: usize = 64;

/// The 2D preview's picture and how it is looked at.
pub struct View2d {
    /// Repeats across (and down): 1, 2 or 3.
    pub tiles: u32,
    /// Magnification (1: the picture fits the view).
    pub zoom: f32,
    /// Offset of the picture's centre, in points.
    pub pan: egui::Vec2,
    texture: Option<egui::TextureHandle>,
    /// The picture as uploaded, kept to upload again with the other filtering.
    image: Option<egui::ColorImage>,
    /// Whether the texture is drawn nearest-texel (zoomed in) rather than smoothly.
    nearest: bool,
    /// The numbers behind the picture.
    pub values: Option<Values>,
    /// Their histogram and statistics, per channel.
    pub stats: Vec<ChannelStats>,
    /// The texel under the pointer and its reading, as of the last frame.
    pub probe: Option<Probe>,
    /// Where the picture was last drawn, on screen.
    pub rect: egui::Rect,
}

impl Default for View2d {
    fn default() -> View2d {
        View2d {
            tiles: 1,
            zoom: 1.0,
            pan: egui::Vec2::ZERO,
            texture: None,
            image: None,
            nearest: false,
            values: None,
            stats: Vec::new(),
            probe: None,
            rect: egui::Rect::NOTHING,
        }
    }
}

/// One channel's distribution over the picture.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelStats {
    /// Smallest value.
    pub min: f32,
    /// Largest value.
    pub max: f32,
    /// Mean value.
    pub mean: f32,
    /// Texels per bin of [0, 1] (values beyond it in the end bins).
    pub bins: [u32; BINS],
}

/// What the pointer reads: a texel and its channels.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// The texel, from the picture's top-left corner.
    pub texel: [usize; 2],
    /// Its values as computed (a colour linear).
    pub values: Vec<f32>,
    /// The 8-bit levels shown for it.
    pub levels: Vec<u8>,
}

impl Probe {
    /// The reading as the view writes it.
    pub fn text(&self) -> String {
        let values: Vec<String> = self.values.iter().map(|v| format!("{v:.4}")).collect();
        let levels: Vec<String> = self.levels.iter().map(|v| v.to_string()).collect();
        format!("texel {}, {}: {} · 8-bit {}", self.texel[0], self.texel[1], values.join(" "), levels.join(" "))
    }
}

/// Statistics of each channel of `values`.
pub fn stats(values: &Values) -> Vec<ChannelStats> {
    (0..values.channels)
        .map(|c| {
            let column = values.data.iter().skip(c).step_by(values.channels.max(1));
            let mut s = ChannelStats { min: f32::MAX, max: f32::MIN, mean: 0.0, bins: [0; BINS] };
            let mut sum = 0.0f64;
            let mut n = 0usize;
            for &v in column.filter(|v| v.is_finite()) {
                s.min = s.min.min(v);
                s.max = s.max.max(v);
                sum += v as f64;
                n += 1;
                s.bins[((v.clamp(0.0, 1.0) * BINS as f32) as usize).min(BINS - 1)] += 1;
            }
            s.mean = if n > 0 { (sum / n as f64) as f32 } else { 0.0 };
            if n == 0 {
                (s.min, s.max) = (0.0, 0.0);
            }
            s
        })
        .collect()
}

impl View2d {
    /// Whether texels are drawn as squares (zoomed in past a pixel and a half a texel).
    pub fn nearest(&self) -> bool {
        self.nearest
    }

    /// Takes a new picture (and the numbers behind it) from the worker.
    pub fn set_picture(&mut self, ctx: &egui::Context, image: egui::ColorImage, values: Option<Values>) {
        let options = filtering(self.nearest);
        match &mut self.texture {
            Some(t) => t.set(image.clone(), options),
            None => self.texture = Some(ctx.load_texture("preview", image.clone(), options)),
        }
        self.image = Some(image);
        self.stats = values.as_ref().map(stats).unwrap_or_default();
        self.values = values;
    }

    /// The repeat, zoom and reset controls.
    pub fn controls(&mut self, ui: &mut egui::Ui) {
        for n in 1..=3 {
            ui.selectable_value(&mut self.tiles, n, format!("{n} × {n}"))
                .on_hover_text("Repeat the texture, to see whether it tiles");
        }
        if ui.small_button("reset view").clicked() {
            self.zoom = 1.0;
            self.pan = egui::Vec2::ZERO;
        }
    }

    /// The picture over `side` points, the reading under the pointer and the histogram.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let below = 2.0 * ui.spacing().interact_size.y + HISTOGRAM;
        let size = ui.available_width().min(ui.available_height() - below).max(64.0);
        let (rect, response) = ui.allocate_exact_size(egui::Vec2::splat(size), egui::Sense::drag());
        self.rect = rect;
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            self.zoom = (self.zoom * (scroll * 0.002).exp()).clamp(0.25, 32.0);
        }
        self.pan += response.drag_delta();
        let tiles = self.tiles.clamp(1, 3) as f32;
        let side = size * self.zoom / tiles;
        let start = rect.center() + self.pan - egui::Vec2::splat(side * tiles / 2.0);
        self.probe = response.hover_pos().and_then(|p| self.read(p, start, side));
        match &self.probe {
            Some(p) => ui.monospace(p.text()),
            None => ui.weak("Point at the picture to read a texel."),
        };
        self.histogram(ui);
        // Painted last, so the text and histogram join the panel's draw call before it.
        self.draw(ui, rect, start, side);
    }

    fn draw(&mut self, ui: &egui::Ui, rect: egui::Rect, start: egui::Pos2, side: f32) {
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, egui::Color32::from_gray(20));
        let Some(t) = &self.texture else { return };
        // Texels as squares once each covers more than a pixel and a half.
        let texel_px = side * ui.ctx().pixels_per_point() / t.size()[0].max(1) as f32;
        let nearest = texel_px > 1.5;
        if nearest != self.nearest {
            self.nearest = nearest;
            if let (Some(t), Some(image)) = (&mut self.texture, &self.image) {
                t.set(image.clone(), filtering(nearest));
            }
        }
        let Some(t) = &self.texture else { return };
        let n = self.tiles.clamp(1, 3);
        for ty in 0..n {
            for tx in 0..n {
                let r =
                    egui::Rect::from_min_size(start + egui::vec2(tx as f32, ty as f32) * side, egui::Vec2::splat(side));
                let uv = egui::Rect::from_min_max(egui::Pos2::ZERO, egui::Pos2::new(1.0, 1.0));
                painter.image(t.id(), r, uv, egui::Color32::WHITE);
            }
        }
    }

    /// The texel at screen point `p` of tiles `side` points wide from `start`.
    fn read(&self, p: egui::Pos2, start: egui::Pos2, side: f32) -> Option<Probe> {
        let image = self.image.as_ref()?;
        let [w, h] = image.size;
        let local = (p - start) / side;
        let n = self.tiles.clamp(1, 3) as f32;
        if local.x < 0.0 || local.y < 0.0 || local.x >= n || local.y >= n {
            return None;
        }
        let x = ((local.x.fract() * w as f32) as usize).min(w - 1);
        let y = ((local.y.fract() * h as f32) as usize).min(h - 1);
        let k = y * w + x;
        let px = image.pixels[k];
        let values = self.values.as_ref().map(|v| v.pixel(k).to_vec()).unwrap_or_default();
        let levels = match values.len() {
            1 => vec![px.r()],
            _ => vec![px.r(), px.g(), px.b()],
        };
        Some(Probe { texel: [x, y], values, levels })
    }

    fn histogram(&self, ui: &mut egui::Ui) {
        let (rect, _) =
            ui.allocate_exact_size(egui::vec2(ui.available_width(), HISTOGRAM - 20.0), egui::Sense::hover());
        // The panel's own clip: no draw call of its own (the bars stay inside `rect`).
        let painter = ui.painter();
        painter.rect_filled(rect, 2.0, egui::Color32::from_gray(24));
        let colours = match self.stats.len() {
            1 => vec![egui::Color32::from_gray(200)],
            _ => vec![
                egui::Color32::from_rgba_unmultiplied(230, 80, 70, 150),
                egui::Color32::from_rgba_unmultiplied(90, 210, 90, 150),
                egui::Color32::from_rgba_unmultiplied(90, 140, 240, 150),
            ],
        };
        let tallest = self.stats.iter().flat_map(|s| s.bins).max().unwrap_or(1).max(1) as f32;
        let w = rect.width() / BINS as f32;
        for (s, colour) in self.stats.iter().zip(colours) {
            for (b, &count) in s.bins.iter().enumerate() {
                let h = (count as f32 / tallest).sqrt() * rect.height();
                let x = rect.min.x + b as f32 * w;
                painter.rect_filled(
                    egui::Rect::from_min_max(egui::pos2(x, rect.max.y - h), egui::pos2(x + w, rect.max.y)),
                    0.0,
                    colour,
                );
            }
        }
        let names = if self.stats.len() == 1 { vec![""] } else { vec!["R ", "G ", "B "] };
        let text: Vec<String> = self
            .stats
            .iter()
            .zip(names)
            .map(|(s, n)| format!("{n}min {:.3} max {:.3} mean {:.3}", s.min, s.max, s.mean))
            .collect();
        ui.small(text.join(" · "));
    }
}

/// Height of the histogram and its line of figures, in points.
const HISTOGRAM: f32 = 64.0;

fn filtering(nearest: bool) -> egui::TextureOptions {
    match nearest {
        true => egui::TextureOptions { magnification: egui::TextureFilter::Nearest, ..egui::TextureOptions::LINEAR },
        false => egui::TextureOptions::LINEAR,
    }
}

impl crate::editor::Editor {
    /// The previews as they are now, as a graph file keeps them.
    pub fn view_settings(&self) -> crate::graph::View {
        let mut v = crate::graph::View {
            preview: if self.show_3d { "3d" } else { "2d" }.into(),
            channel: self.preview_channel.name().into(),
            zoom: self.view2d.zoom,
            tiles: self.view2d.tiles,
            ..Default::default()
        };
        if let Some(s) = self.view3d.as_ref().map(|v| &v.settings) {
            v.mesh = s.shape.name().into();
            v.mapping = s.mapping.name().into();
            v.light = s.light.map(f32::to_degrees);
            v.background = s.background;
        }
        v
    }

    /// Shows the previews as `view` says (a name it does not know keeps what is shown).
    pub fn apply_view_settings(&mut self, view: &crate::graph::View) {
        use crate::mesh::Shape;
        use crate::preview3d::Mapping;
        self.show_3d = view.preview == "3d" && self.view3d.is_some();
        if let Some(c) = crate::bake::Channel::from_name(&view.channel) {
            self.preview_channel = c;
        }
        if view.zoom.is_finite() {
            self.view2d.zoom = view.zoom.clamp(0.25, 32.0);
        }
        self.view2d.tiles = view.tiles.clamp(1, 3);
        if let Some(s) = self.view3d.as_mut().map(|v| &mut v.settings) {
            if let Some(shape) = Shape::ALL.into_iter().find(|m| m.name() == view.mesh) {
                s.shape = shape;
                s.user_mesh = None;
            }
            if let Some(m) = Mapping::ALL.into_iter().find(|m| m.name() == view.mapping) {
                s.mapping = m;
            }
            if view.light.iter().all(|a| a.is_finite()) {
                s.light = view.light.map(f32::to_radians);
            }
            if view.background.iter().all(|c| c.is_finite()) {
                s.background = view.background.map(|c| c.clamp(0.0, 1.0));
            }
        }
    }
}
