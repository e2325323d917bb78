//! Labels that do not overlap: each label is tried at a few places around its point
//! (right-above, left-above, right-below, left-below, then further out) and put at the
//! first where its box meets no box placed or blocked before and stays inside the
//! plotting area; a label with no free place is left out rather than drawn over another.

/// A box in pixels: `(left, top, right, bottom)`.
pub(crate) type Boxed = (i32, i32, i32, i32);

/// The place finder of one picture.
#[derive(Debug, Clone)]
pub(crate) struct Placer {
    area: Boxed,
    taken: Vec<Boxed>,
}

fn overlap(a: Boxed, b: Boxed) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

impl Placer {
    /// A finder for labels inside `area`.
    pub(crate) fn new(area: Boxed) -> Self {
        Self {
            area,
            taken: Vec::new(),
        }
    }

    /// Keep labels off `b` (a marker, a legend).
    pub(crate) fn block(&mut self, b: Boxed) {
        self.taken.push(b);
    }

    /// The top-left corner for a label of `size` (w, h) beside the point `p`, now taken;
    /// `None` when every candidate place meets another box or leaves the area.
    pub(crate) fn place(&mut self, p: (i32, i32), size: (u32, u32)) -> Option<(i32, i32)> {
        let (w, h) = (size.0 as i32, size.1 as i32);
        let gap = 5;
        for ring in 0..3 {
            let up = gap + ring * (h + 2);
            for (dx, dy) in [
                (gap, -h - up),
                (-w - gap, -h - up),
                (gap, up),
                (-w - gap, up),
                (-w / 2, -h - up - gap),
                (-w / 2, up + gap),
            ] {
                let b = (p.0 + dx, p.1 + dy, p.0 + dx + w, p.1 + dy + h);
                let inside = b.0 >= self.area.0
                    && b.1 >= self.area.1
                    && b.2 <= self.area.2
                    && b.3 <= self.area.3;
                if inside && !self.taken.iter().any(|&t| overlap(t, b)) {
                    self.taken.push(b);
                    return Some((b.0, b.1));
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_at_one_point_never_overlap() {
        let mut p = Placer::new((0, 0, 400, 300));
        let mut boxes = Vec::new();
        // ten labels at the same point: each placed one is clear of all others
        for _ in 0..10 {
            if let Some((x, y)) = p.place((200, 150), (40, 12)) {
                boxes.push((x, y, x + 40, y + 12));
            }
        }
        assert!(boxes.len() >= 6, "{} placed", boxes.len());
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                assert!(!overlap(*a, *b), "{a:?} {b:?}");
            }
            assert!(a.0 >= 0 && a.1 >= 0 && a.2 <= 400 && a.3 <= 300);
        }
    }

    #[test]
    fn a_blocked_box_and_the_area_edge_are_avoided() {
        let mut p = Placer::new((0, 0, 100, 100));
        p.block((0, 0, 100, 50));
        // near the top-left corner: the only room is below and to the right
        let (x, y) = p.place((10, 55), (30, 10)).unwrap();
        assert!(y >= 50 && x >= 0, "{x} {y}");
        // a label larger than the area has no place
        assert!(p.place((50, 80), (200, 10)).is_none());
    }
}
