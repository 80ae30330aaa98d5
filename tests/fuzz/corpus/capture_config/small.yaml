rgb_camera: {id: fake:RGB, width: 64, height: 48}
nir_camera: {id: fake:NIR}
buffers: 4
frame_timeout_ms: 500
