"""A live window of the simulated field (`istallion sim --view`), with pygame.

Optional: pygame is only imported when a view is asked for. Drawn every
`every` control cycles so that it costs little; closing the window stops
drawing, never the run.
"""
from __future__ import annotations

import math
import os

from .field import Box, Cylinder

SCALE = 2.0  # pixels per cm
MARGIN = 20


class LiveView:
    def __init__(self, field, every: int = 2):
        try:
            os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
            import pygame
        except ImportError:
            raise RuntimeError("--view needs pygame: pip install pygame") from None
        self.pg = pygame
        self.field = field
        self.every = max(1, every)
        self.count = 0
        self.closed = False
        w = field.size_tiles[0] * field.tile_cm
        h = field.size_tiles[1] * field.tile_cm
        self.h_cm = h
        pygame.display.init()  # not pygame.init(): no audio device is needed
        pygame.font.init()
        self.screen = pygame.display.set_mode((int(w * SCALE) + 2 * MARGIN, int(h * SCALE) + 2 * MARGIN + 24))
        pygame.display.set_caption("iStallion simulator")
        self.font = pygame.font.Font(None, 22)
        self.true_path: list = []
        self.est_path: list = []

    def px(self, x: float, y: float) -> tuple[int, int]:
        return int(MARGIN + x * SCALE), int(MARGIN + (self.h_cm - y) * SCALE)

    def update(self, t: float, truth, est, status: str = "") -> None:
        if self.closed:
            return
        self.count += 1
        self.true_path.append(self.px(truth.x_cm, truth.y_cm))
        if est is not None:
            self.est_path.append(self.px(est.x_cm, est.y_cm))
        if self.count % self.every:
            return
        pg = self.pg
        for event in pg.event.get():
            if event.type == pg.QUIT:
                self.close()
                return
        self.draw(t, truth, est, status)

    def draw(self, t, truth, est, status) -> None:
        pg, f, s = self.pg, self.field, self.screen
        s.fill((250, 250, 245))
        w, h = f.size_tiles[0] * f.tile_cm, f.size_tiles[1] * f.tile_cm
        for k in range(1, f.size_tiles[0]):
            pg.draw.line(s, (190, 190, 190), self.px(k * f.tile_cm, 0), self.px(k * f.tile_cm, h))
        for k in range(1, f.size_tiles[1]):
            pg.draw.line(s, (190, 190, 190), self.px(0, k * f.tile_cm), self.px(w, k * f.tile_cm))
        pg.draw.rect(s, (40, 40, 40), (*self.px(0, h), int(w * SCALE), int(h * SCALE)), 3)
        for ob in f.obstacles:
            if isinstance(ob, Box):
                pg.draw.polygon(s, (130, 130, 130), [self.px(x, y) for x, y in ob.corners_cm()])
            elif isinstance(ob, Cylinder):
                pg.draw.circle(s, (130, 130, 130), self.px(*ob.center_cm), int(ob.radius_cm * SCALE))
        for tg in f.targets:
            pg.draw.circle(s, (210, 40, 40), self.px(*tg.center_cm), int(tg.radius_cm * SCALE), 2)
        if len(self.true_path) > 1:
            pg.draw.lines(s, (30, 90, 200), False, self.true_path, 2)
        if len(self.est_path) > 1:
            pg.draw.lines(s, (230, 130, 0), False, self.est_path, 1)
        self._robot(truth, (30, 90, 200))
        if est is not None:
            self._robot(est, (230, 130, 0))
        text = f"t = {t:7.2f} s   true ({truth.x_cm:6.1f}, {truth.y_cm:6.1f}, {truth.theta_deg:5.1f}°)   {status}"
        s.blit(self.font.render(text, True, (20, 20, 20)), (MARGIN, int(h * SCALE) + 2 * MARGIN - 4))
        pg.display.flip()

    def _robot(self, pose, colour) -> None:
        th = math.radians(pose.theta_deg)
        c = self.px(pose.x_cm, pose.y_cm)
        tip = self.px(pose.x_cm + 12 * math.sin(th), pose.y_cm + 12 * math.cos(th))
        self.pg.draw.circle(self.screen, colour, c, int(8 * SCALE), 2)
        self.pg.draw.line(self.screen, colour, c, tip, 3)

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.pg.display.quit()
