rgb_camera: {id: "", pixel_format: "", width: 0, height: 0, exposure_us: 0, gain: -1}  # 0/"" = as is
nir_camera: {id: "", pixel_format: "", width: 0, height: 0, exposure_us: 0, gain: -1}
trigger: software              # software | hardware
master: rgb                    # hardware: the free-running camera
frame_rate: 10.0               # hardware: master's rate
software_trigger_frame_rate: 0 # software: written to AcquisitionFrameRate when > 0 (--fake: 200)
pair_tolerance_ms: 20.0
timestamp: system              # system | device
frame_timeout_ms: 1000.0
on_camera_lost: stop           # stop | wait
reconnect_timeout_s: 10.0
buffers: 8
image_format: png              # png | tiff
features: {line_selector: LineSelector, line_mode: LineMode, line_source: LineSource,
           trigger_selector: TriggerSelector, trigger_mode: TriggerMode,
           trigger_source: TriggerSource, trigger_activation: TriggerActivation,
           trigger_software: TriggerSoftware, frame_rate: AcquisitionFrameRate,
           frame_rate_enable: AcquisitionFrameRateEnable, frame_start: FrameStart,
           strobe_line: Line1, strobe_source: ExposureActive, input_line: Line0,
           activation: RisingEdge}
exposure: {enabled: true, target_l: 50.0, grid_rows: 5, grid_cols: 5, weights: [],
           kp: 0.015, ki: 0.015, kd: 0.0, integral_limit: 400.0}
gray_card: {enabled: false, x: 0.35, y: 0.0, width: 0.3, height: 0.06,
            rgb_reference: [0.5, 0.5, 0.5], nir_reference: 0.5}
