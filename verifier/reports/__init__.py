"""What people read: the report folder (written safely), its summary documents and
terminal text, HTML pages, SVG pictures, epoch plots, and the synthesis and proof
reports."""

__all__ = ["folder", "summary", "html", "svg", "plots", "synthesis", "proofs", "graph_drawing"]
