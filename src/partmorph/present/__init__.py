"""What people look at: renders, plots, the viewer page, the tables and the
paper's published figures beside them."""
