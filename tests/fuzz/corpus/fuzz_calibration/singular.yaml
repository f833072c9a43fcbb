image_width: 640
image_height: 480
camera_matrix:
  rows: 3
  cols: 3
  data: [0, 0, 320, 0, 0, 240, 0, 0, 0]
